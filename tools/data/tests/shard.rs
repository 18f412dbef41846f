//! `generate --shard i/n` + `merge` build the same dataset as one unsharded
//! `generate`: every object file byte for byte, and `dataset.json` up to its
//! timing fields. Runs the real binary.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_partialbigrasp-data"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pbg-shard-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(args: &[&str]) -> std::process::Output {
    bin().args(args).output().expect("run partialbigrasp-data")
}

fn ok(args: &[&str]) {
    let o = run(args);
    assert!(o.status.success(), "{args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
}

/// Every file under `root/objects`, relative path → bytes.
fn files(root: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, d: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.insert(p.strip_prefix(base).unwrap().display().to_string(), std::fs::read(&p).unwrap());
            }
        }
    }
    let mut m = BTreeMap::new();
    walk(root, &root.join("objects"), &mut m);
    m
}

/// `dataset.json` without what depends on the machine and the clock.
fn manifest(root: &Path) -> serde_json::Value {
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root.join("dataset.json")).unwrap()).unwrap();
    j.as_object_mut().unwrap().remove("threads");
    let st = j["stats"].as_object_mut().unwrap();
    st.remove("total_seconds");
    st.remove("seconds_per_object_mean");
    for o in j["objects"].as_array_mut().unwrap() {
        o.as_object_mut().unwrap().remove("seconds");
    }
    j
}

#[test]
fn three_shards_merged_equal_the_unsharded_run() {
    let common = ["--objects", "5", "--views", "1", "--seed", "11", "--categories", "tray,stool,crate"];
    let a = tmp("whole");
    let b = tmp("sharded");
    let (sa, sb) = (a.display().to_string(), b.display().to_string());
    ok(&[&["generate", "--out", &sa, "--threads", "2"][..], &common].concat());
    // the shards run in any order, each with its own thread count
    for (k, th) in [(2, "1"), (0, "2"), (1, "1")] {
        let shard = format!("{k}/3");
        ok(&[&["generate", "--out", &sb, "--threads", th, "--shard", &shard][..], &common].concat());
    }
    assert!(!b.join("dataset.json").exists(), "a shard must not write the manifest");
    // two objects of five per shard at most: shard 0 owns 0 and 3
    let s0: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(b.join("shards/shard-0000-of-0003.json")).unwrap()).unwrap();
    let ids: Vec<&str> = s0["objects"].as_array().unwrap().iter().map(|o| o["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["obj_00000", "obj_00003"]);
    ok(&["merge", "--out", &sb]);

    let (fa, fb) = (files(&a), files(&b));
    assert!(fa.len() > 5 * 6, "{} files", fa.len());
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (k, v) in &fa {
        assert!(v == &fb[k], "{k} differs between the sharded and the unsharded run");
    }
    let (ma, mb) = (manifest(&a), manifest(&b));
    assert_eq!(ma["splits"], mb["splits"]);
    assert_eq!(ma, mb);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn merge_names_a_missing_shard_and_bad_shards_are_refused() {
    let b = tmp("missing");
    let sb = b.display().to_string();
    ok(&["generate", "--out", &sb, "--objects", "2", "--views", "1", "--categories", "tray", "--shard", "1/2"]);
    let o = run(&["merge", "--out", &sb]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shards [0] of 2 are missing"), "{err}");
    for bad in ["2/2", "a/2", "1"] {
        let o = run(&["generate", "--out", &sb, "--objects", "2", "--shard", bad]);
        assert!(!o.status.success(), "--shard {bad} accepted");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
    }
    let o = run(&["generate", "--out", &sb, "--recipe", "v1", "--objects", "3"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--recipe v1 fixes"));
    let _ = std::fs::remove_dir_all(&b);
}

/// The committed Slurm script (`tools/data/cluster/slurm-generate.sh`), run here
/// as two array tasks through Slurm's own variables, then `merge`: the same
/// dataset as one unsharded `generate`. The Kubernetes Job runs the same
/// command line with its completion index (checked textually).
#[test]
fn the_slurm_array_script_run_as_two_tasks_equals_the_unsharded_run() {
    let common = ["--objects", "4", "--views", "1", "--seed", "5", "--categories", "tray,box"];
    let a = tmp("slurm-whole");
    let b = tmp("slurm-array");
    let (sa, sb) = (a.display().to_string(), b.display().to_string());
    ok(&[&["generate", "--out", &sa, "--threads", "2"][..], &common].concat());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("cluster/slurm-generate.sh");
    for task in ["1", "0"] {
        let o = Command::new("bash")
            .arg(&script)
            .arg(&sb)
            .args(common)
            .env("SLURM_ARRAY_TASK_ID", task)
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .env("SLURM_CPUS_PER_TASK", "1")
            .env("PBG_DATA_BIN", env!("CARGO_BIN_EXE_partialbigrasp-data"))
            .output()
            .unwrap();
        assert!(o.status.success(), "task {task}: {}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(b.join("shards/shard-0000-of-0002.json").exists() && b.join("shards/shard-0001-of-0002.json").exists());
    ok(&["merge", "--out", &sb]);
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (k, v) in &fa {
        assert!(v == &fb[k], "{k} differs between the Slurm array and the unsharded run");
    }
    assert_eq!(manifest(&a), manifest(&b));
    // outside an array the script says what it needs
    let o = Command::new("bash").arg(&script).arg(&sb).env_remove("SLURM_ARRAY_TASK_ID").output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("Slurm array"));
    // the Kubernetes Job: an Indexed Job that shards by its completion index
    let k8s = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("cluster/k8s-generate.yaml")).unwrap();
    assert!(k8s.contains("completionMode: Indexed") && k8s.contains("--shard \"$JOB_COMPLETION_INDEX/$SHARDS\""));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}
