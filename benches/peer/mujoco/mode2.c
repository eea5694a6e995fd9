// The mode-2 cutting cycle in MuJoCo: PD servos on dacr's joint reference, and the
// clearance queries of dacr's monitor at every control step.
//
//   mode2 DIR TIMESTEP OUT.csv
//
// DIR holds what model.py writes: dacr_mujoco.xml, reference.csv (t and the seven desired
// joint values per control step) and pairs.csv (kind, geom, geom). TIMESTEP is the physics
// step in seconds; it must divide the control period (0.1 s). The servo targets are the
// reference interpolated linearly in time, set before every physics step (held at the
// last value after its last row). At every control step, the start and the end included
// (461 checks, as dacr's monitor makes at a 0.1 s step), the runner makes every pair's
// query with mj_geomDistance and keeps the smallest arm-arm, arm-platform and arm-wall
// distances. OUT.csv gets t, the measured joints and the three minima per control step;
// stdout one JSON line of figures. The joint figures are over the control steps from
// RMSE_FROM on, up to the last reference row (dacr's `joint_rmse`: steps 100..459).

#define _POSIX_C_SOURCE 199309L  // clock_gettime

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <mujoco/mujoco.h>

#define CONTROL_PERIOD 0.1  // s
#define DURATION 46.0       // s
#define RMSE_FROM 100       // control step (dacr's RMSE_FROM_STEP)
#define DISTMAX 20.0        // m: above every pair's distance, so every query is computed
#define MAXREF 1000
#define MAXPAIRS 256
#define NJ 7

static const char* KINDS[3] = {"arm_arm", "arm_platform", "arm_wall"};

static void fail(const char* what, const char* detail) {
  fprintf(stderr, "mode2: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
  exit(1);
}

// MuJoCo's warnings to stderr, so that stdout stays one JSON line (and no log file is written)
static void warn(const char* msg) { fprintf(stderr, "mode2: MuJoCo: %s\n", msg); }

static double ref[MAXREF][NJ + 1];  // t, then the joints in the model's order
static int nref;

// the reference at time t, linear between rows, held after the last
static void target(double t, double* q) {
  int k = (int)floor(t / CONTROL_PERIOD);
  if (k >= nref - 1) {
    memcpy(q, &ref[nref - 1][1], NJ * sizeof(double));
    return;
  }
  double w = (t - ref[k][0]) / (ref[k + 1][0] - ref[k][0]);
  for (int j = 0; j < NJ; j++) q[j] = ref[k][1 + j] + w * (ref[k + 1][1 + j] - ref[k][1 + j]);
}

static FILE* open_in(const char* dir, const char* name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE* f = fopen(path, "r");
  if (!f) fail("cannot read", path);
  return f;
}

int main(int argc, char** argv) {
  if (argc != 4) fail("usage: mode2 DIR TIMESTEP OUT.csv", NULL);
  const char* dir = argv[1];
  double dt = atof(argv[2]);
  long per = lround(CONTROL_PERIOD / dt);
  if (dt <= 0 || per < 1 || fabs(per * dt - CONTROL_PERIOD) > 1e-12) fail("the step must divide 0.1 s", argv[2]);
  long nctrl = lround(DURATION / CONTROL_PERIOD);
  mju_user_warning = warn;

  char path[4096], error[1000] = "";
  snprintf(path, sizeof path, "%s/dacr_mujoco.xml", dir);
  mjModel* m = mj_loadXML(path, NULL, error, sizeof error);
  if (!m) fail("cannot load the model", error);
  if (m->njnt != NJ || m->nu != NJ) fail("the model is not the DACR's seven servoed joints", NULL);
  m->opt.timestep = dt;
  mjData* d = mj_makeData(m);
  mj_resetDataKeyframe(m, d, mj_name2id(m, mjOBJ_KEY, "initial"));

  char line[4096];
  FILE* f = open_in(dir, "reference.csv");
  if (!fgets(line, sizeof line, f)) fail("empty reference", NULL);
  while (nref < MAXREF && fgets(line, sizeof line, f)) {
    char* p = line;
    for (int c = 0; c <= NJ; c++) ref[nref][c] = strtod(p, &p), p += (*p == ',');
    nref++;
  }
  fclose(f);

  int pair[MAXPAIRS][3], npairs = 0;  // kind, geom, geom
  f = open_in(dir, "pairs.csv");
  while (npairs < MAXPAIRS && fgets(line, sizeof line, f)) {
    char* kind = strtok(line, ",\n");
    char* a = strtok(NULL, ",\n");
    char* b = strtok(NULL, ",\n");
    if (!kind || !b) continue;
    int k = 0;
    while (k < 3 && strcmp(kind, KINDS[k])) k++;
    int ga = mj_name2id(m, mjOBJ_GEOM, a), gb = mj_name2id(m, mjOBJ_GEOM, b);
    if (k == 3 || ga < 0 || gb < 0) fail("bad pair", a);
    pair[npairs][0] = k, pair[npairs][1] = ga, pair[npairs][2] = gb, npairs++;
  }
  fclose(f);
  fprintf(stderr, "mode2: %d distance pairs, %ld checks\n", npairs, nctrl + 1);

  FILE* out = fopen(argv[3], "w");
  if (!out) fail("cannot write", argv[3]);
  fprintf(out, "t");
  for (int j = 0; j < NJ; j++) fprintf(out, ",q.%s", mj_id2name(m, mjOBJ_JOINT, j));
  fprintf(out, ",arm_arm,arm_platform,arm_wall\n");

  double sum2[NJ] = {0}, maxerr[NJ] = {0}, min[3] = {INFINITY, INFINITY, INFINITY}, min_t[3] = {0};
  int min_pair[3] = {0}, nerr = 0, finite = 1;
  long queries = 0;
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (long k = 0; k <= nctrl; k++) {
    double t = k * CONTROL_PERIOD;
    mj_kinematics(m, d);  // the geoms' poses at this qpos (mj_step leaves those of the last)
    double step_min[3] = {INFINITY, INFINITY, INFINITY};
    for (int p = 0; p < npairs; p++) {
      double dist = mj_geomDistance(m, d, pair[p][1], pair[p][2], DISTMAX, NULL);
      int kind = pair[p][0];
      queries++;
      if (dist < step_min[kind]) step_min[kind] = dist;
      if (dist < min[kind]) min[kind] = dist, min_t[kind] = t, min_pair[kind] = p;
    }
    fprintf(out, "%.10g", t);
    for (int j = 0; j < NJ; j++) fprintf(out, ",%.10g", d->qpos[m->jnt_qposadr[j]]);
    fprintf(out, ",%.10g,%.10g,%.10g\n", step_min[0], step_min[1], step_min[2]);
    if (k >= RMSE_FROM && k < nref) {
      for (int j = 0; j < NJ; j++) {
        double e = d->qpos[m->jnt_qposadr[j]] - ref[k][1 + j];
        sum2[j] += e * e;
        if (fabs(e) > maxerr[j]) maxerr[j] = fabs(e);
      }
      nerr++;
    }
    for (int j = 0; j < NJ; j++) finite &= isfinite(d->qpos[j]);
    if (k == nctrl) break;
    for (long s = 0; s < per; s++) {
      target((k * per + s) * dt, d->ctrl);
      mj_step(m, d);
    }
  }
  clock_gettime(CLOCK_MONOTONIC, &t1);
  fclose(out);

  // a diverging step shows as a bad acceleration, which MuJoCo answers by resetting the state
  int stable = finite && d->warning[mjWARN_BADQACC].number == 0;
  printf("{\"timestep_s\":%g,\"physics_steps\":%ld,\"control_steps\":%ld,\"checks\":%ld,\"pairs\":%d,"
         "\"queries\":%ld,\"stable\":%s,\"rmse_from_step\":%d,\"error_samples\":%d,",
         dt, nctrl * per, nctrl, nctrl + 1, npairs, queries, stable ? "true" : "false", RMSE_FROM, nerr);
  const char* names[2] = {"joint_rmse", "max_abs_error"};
  for (int n = 0; n < 2; n++) {
    printf("\"%s\":{", names[n]);
    for (int j = 0; j < NJ; j++)
      printf("%s\"%s\":%.10g", j ? "," : "", mj_id2name(m, mjOBJ_JOINT, j),
             n ? maxerr[j] : sqrt(sum2[j] / (nerr ? nerr : 1)));
    printf("},");
  }
  for (int k = 0; k < 3; k++) {
    int p = min_pair[k];
    printf("\"min_%s_m\":%.10g,\"min_%s_t_s\":%g,\"min_%s_pair\":[\"%s\",\"%s\"],", KINDS[k], min[k], KINDS[k],
           min_t[k], KINDS[k], mj_id2name(m, mjOBJ_GEOM, pair[p][1]), mj_id2name(m, mjOBJ_GEOM, pair[p][2]));
  }
  printf("\"loop_s\":%.6f}\n", (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec));

  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
