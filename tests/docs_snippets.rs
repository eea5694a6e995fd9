//! What the README and docs/ show a user to type works as typed: every RON block reads as
//! the scenario or sweep it shows, and every `--set` override in running text applies to
//! a shipped scenario.

mod common;

use common::docs::{fenced, pages, shell_words};
use common::repo_path;
use dacr::scenario::Scenario;
use dacr::sim::model::Model;

#[test]
fn every_ron_block_of_the_docs_reads_as_the_scenario_or_sweep_it_shows() {
    let mut read = 0;
    for (name, page) in pages() {
        for block in fenced(&page).into_iter().filter(|b| b.language == "ron") {
            let (line, text) = (block.line, block.text);
            let place = format!("{name}:{line}");
            let trimmed = text.trim_start();
            if trimmed.starts_with("Sweep(") {
                // written beside nothing: its base is found among the shipped files
                let dir = common::scratch(&format!("snippet-{}", line));
                std::fs::create_dir_all(&dir).unwrap();
                let file = dir.join("sweep.ron");
                std::fs::write(&file, &text).unwrap();
                let (planned, _, _) = dacr::sweep::plan::expand_file(&file).unwrap_or_else(|e| panic!("{place}: {e}"));
                assert!(planned.info.runs > 0, "{place}");
                let _ = std::fs::remove_dir_all(&dir);
            } else {
                // a field of a scenario (`rock: (...),`) or a whole one
                let scenario = if trimmed.starts_with('(') { text.clone() } else { format!("(\n{text})") };
                let file = Scenario::from_ron_str(&scenario, &repo_path("scenarios/snippet.ron"), &[])
                    .unwrap_or_else(|e| panic!("{place}: {e}"));
                Model::build(&file).unwrap_or_else(|e| panic!("{place}: {e}"));
            }
            read += 1;
        }
    }
    assert!(read >= 3, "the README's sweep, rock.md's rock and sweeps.md's sweep: {read}");
}

#[test]
fn every_set_override_in_the_docs_applies_to_the_shipped_mode2() {
    let mut applied = 0;
    for (name, page) in pages() {
        // the text of every inline code span, joined across a line break
        let text = page.replace('\n', " ");
        for span in text.split('`').skip(1).step_by(2) {
            if !span.starts_with("--set ") {
                continue;
            }
            let words = shell_words(span).unwrap_or_else(|e| panic!("{name}: {e}"));
            let overrides: Vec<String> =
                words.chunks(2).filter(|w| w[0] == "--set" && w.len() == 2).map(|w| w[1].clone()).collect();
            // placeholders and the outcome line's own wording are no overrides to type
            if overrides.iter().any(|o| {
                o.contains("PATH=VALUE") || o.contains('$') || o.contains("...") || o.contains('…') || o.ends_with(':')
            }) {
                continue;
            }
            Scenario::load(&repo_path("scenarios/mode2.ron"), &overrides)
                .unwrap_or_else(|e| panic!("{name}: `{span}`: {e}"));
            applied += 1;
        }
    }
    assert!(applied >= 5, "the README's examples of --set: {applied}");
}
