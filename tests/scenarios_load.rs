//! Every shipped scenario loads and builds a model.

mod common;

use common::repo_path;

#[test]
fn every_file_in_scenarios_builds_a_model() {
    let mut count = 0;
    for entry in std::fs::read_dir(repo_path("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron")
            && !path.file_name().unwrap().to_string_lossy().starts_with("sweep")
        {
            let file = dacr::scenario::Scenario::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            dacr::sim::model::Model::build(&file).unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
    }
    assert!(count >= 3, "only {count} scenarios found");
}
