//! The cluster templates of `deploy/`, run here as their schedulers would
//! run them, on a small study of the static-load scenario (about 50 steps a
//! run): every task of the Slurm array (`bash deploy/slurm/study.sbatch`
//! with the Slurm variables set), one of them requeued after it was killed,
//! then the merge job, give the runs.csv of a one-machine run byte for byte;
//! `submit.sh` submits the array and the merge after it; the Kubernetes
//! Indexed Job's completions, parallelism and command agree with the shard
//! arguments, and its pods' commands and the merge Job's reproduce the
//! one-machine study too.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_yaml::Value;

const BIN: &str = env!("CARGO_BIN_EXE_spacearm");

/// A study of the static-load test whose runs take a few milliseconds.
fn study_file(dir: &Path) -> PathBuf {
    let base = common::workspace().join("scenarios/static_load.yaml");
    let text = format!(
        "extends: {}
name: static_load_study
duration: 0.05
initial:
  base_velocity: [0.0, 0.0, 0.0]
study:
  parameters:
    loads[0].tip.force[0]: {{uniform: {{min: -15, max: -5}}}}
    controller.impedance.damping: [5.0, 10.0, 20.0]
    controller.impedance.singularity.threshold: [1.0e-3, 0.5]
",
        base.display()
    );
    let path = dir.join("study.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `runs.csv` of the study run on one machine, in `dir/single`.
fn one_machine(dir: &Path, runs: usize, seed: u64) -> Vec<u8> {
    let (runs, seed) = (runs.to_string(), seed.to_string());
    let out = common::spacearm_in(
        &[
            "monte-carlo",
            "study.yaml",
            "--runs",
            &runs,
            "--seed",
            &seed,
            "--out",
            "single",
        ],
        dir,
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::read(dir.join("single/runs.csv")).unwrap()
}

fn script(path: &str) -> PathBuf {
    common::workspace().join(path)
}

/// `program args` in `cwd` with `env` added.
fn run(program: &str, args: &[&str], env: &[(&str, String)], cwd: &Path) -> Output {
    Command::new(program)
        .args(args)
        .envs(env.iter().map(|(k, v)| (*k, v)))
        .current_dir(cwd)
        .output()
        .expect("the shell runs")
}

fn ok(out: Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The study parameters of the Slurm scripts, for a study in the current folder.
fn slurm_env(runs: usize, seed: u64) -> Vec<(&'static str, String)> {
    vec![
        ("SPACEARM", BIN.to_string()),
        ("SCENARIO", "study.yaml".into()),
        ("RUNS", runs.to_string()),
        ("SEED", seed.to_string()),
        ("OUT", "cluster".into()),
        ("SLURM_CPUS_PER_TASK", "1".into()),
    ]
}

/// `study.sbatch` as Slurm runs array task `id` of `first..first + count`.
fn slurm_task(dir: &Path, env: &[(&str, String)], id: usize, first: usize, count: usize) -> Output {
    let mut env = env.to_vec();
    env.extend([
        ("SLURM_JOB_ID", "1000".to_string()),
        ("SLURM_ARRAY_JOB_ID", "1000".into()),
        ("SLURM_ARRAY_TASK_ID", id.to_string()),
        ("SLURM_ARRAY_TASK_MIN", first.to_string()),
        ("SLURM_ARRAY_TASK_MAX", (first + count - 1).to_string()),
        ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
    ]);
    run(
        "bash",
        &[script("deploy/slurm/study.sbatch").to_str().unwrap()],
        &env,
        dir,
    )
}

fn rows(csv: &[u8]) -> usize {
    csv.iter().filter(|&&b| b == b'\n').count() - 1
}

#[test]
fn slurm_array_tasks_one_requeued_then_the_merge_give_the_one_machine_study() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_file(dir);
    let (runs, seed, tasks) = (6, 7, 3);
    let single = one_machine(dir, runs, seed);
    let env = slurm_env(runs, seed);
    for id in 0..tasks {
        ok(slurm_task(dir, &env, id, 0, tasks), &format!("task {id}"));
    }
    // Task 1 was killed after its first run, and Slurm requeues it: the
    // rerun keeps that row and runs only the missing one.
    let shard = dir.join("cluster/shard-1/runs.csv");
    let complete = std::fs::read(&shard).unwrap();
    assert_eq!(rows(&complete), 2, "runs 1 and 4");
    let first_row_end = complete
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(1)
        .unwrap()
        .0;
    std::fs::write(&shard, &complete[..=first_row_end]).unwrap();
    ok(slurm_task(dir, &env, 1, 0, tasks), "task 1 requeued");
    assert_eq!(std::fs::read(&shard).unwrap(), complete, "the requeued task's rows");
    // A requeued task that had finished changes nothing.
    let done = std::fs::read(dir.join("cluster/shard-2/runs.csv")).unwrap();
    ok(slurm_task(dir, &env, 2, 0, tasks), "task 2 requeued");
    assert_eq!(std::fs::read(dir.join("cluster/shard-2/runs.csv")).unwrap(), done);

    let mut merge_env = env.clone();
    merge_env.push(("TASKS", tasks.to_string()));
    ok(
        run(
            "bash",
            &[script("deploy/slurm/merge.sbatch").to_str().unwrap()],
            &merge_env,
            dir,
        ),
        "merge",
    );
    let merged = std::fs::read(dir.join("cluster/merged/runs.csv")).unwrap();
    assert_eq!(rows(&merged), runs);
    assert!(merged == single, "the merged runs.csv differs from the one-machine run");
}

#[test]
fn a_one_based_slurm_array_maps_to_shards_from_0_and_a_stepped_array_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_file(dir);
    let env = slurm_env(6, 7);
    // --array=1-3: task 3 is the third shard, 2/3 (runs 2 and 5).
    ok(slurm_task(dir, &env, 3, 1, 3), "task 3 of 1-3");
    let csv = std::fs::read_to_string(dir.join("cluster/shard-2/runs.csv")).unwrap();
    let runs: Vec<_> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(runs, ["2", "5"]);
    // --array=0-4:2 (tasks 0, 2, 4): not one contiguous range.
    let mut stepped = env.clone();
    stepped.extend([
        ("SLURM_ARRAY_TASK_ID", "2".to_string()),
        ("SLURM_ARRAY_TASK_MIN", "0".into()),
        ("SLURM_ARRAY_TASK_MAX", "4".into()),
        ("SLURM_ARRAY_TASK_COUNT", "3".into()),
    ]);
    let out = run(
        "bash",
        &[script("deploy/slurm/study.sbatch").to_str().unwrap()],
        &stepped,
        dir,
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not contiguous"), "{err}");
    // Outside an array task.
    let out = run(
        "bash",
        &[script("deploy/slurm/study.sbatch").to_str().unwrap()],
        &env,
        dir,
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a Slurm array task"));
}

#[test]
fn submit_sh_submits_the_array_then_the_merge_after_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // A stand-in for sbatch: logs its arguments, prints a job id as --parsable does.
    let sbatch = dir.join("sbatch");
    std::fs::write(
        &sbatch,
        "#!/usr/bin/env bash\necho \"$* RUNS=$RUNS TASKS=$TASKS\" >> \"$(dirname \"$0\")/calls\"\nn=$(wc -l < \"$(dirname \"$0\")/calls\")\necho \"$((4241 + n));cluster\"\n",
    )
    .unwrap();
    let submit = script("deploy/slurm/submit.sh");
    let env = [
        ("SBATCH", sbatch.display().to_string()),
        ("RUNS", "100".to_string()),
        ("TASKS", "4".into()),
    ];
    ok(run("chmod", &["+x", sbatch.to_str().unwrap()], &[], dir), "chmod");
    let said = ok(
        run("bash", &[submit.to_str().unwrap(), "--partition=cpu"], &env, dir),
        "submit.sh",
    );
    let calls = std::fs::read_to_string(dir.join("calls")).unwrap();
    let calls: Vec<_> = calls.lines().collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!(
        calls[0].starts_with("--parsable --array=0-3 --export=ALL --partition=cpu "),
        "{}",
        calls[0]
    );
    assert!(
        calls[0].ends_with("deploy/slurm/study.sbatch RUNS=100 TASKS=4"),
        "{}",
        calls[0]
    );
    assert!(
        calls[1].starts_with("--parsable --dependency=afterok:4242 --export=ALL --partition=cpu "),
        "{}",
        calls[1]
    );
    assert!(
        calls[1].ends_with("deploy/slurm/merge.sbatch RUNS=100 TASKS=4"),
        "{}",
        calls[1]
    );
    assert!(
        said.contains("job array 4242") && said.contains("merge job 4243"),
        "{said}"
    );

    let out = run(
        "bash",
        &[submit.to_str().unwrap()],
        &[env[0].clone(), ("RUNS", "3".into()), ("TASKS", "4".into())],
        dir,
    );
    assert_eq!(out.status.code(), Some(2), "more tasks than runs");
}

/// The documents of a YAML file of `deploy/k8s/`.
fn manifests(name: &str) -> Vec<Value> {
    let text = std::fs::read_to_string(script(&format!("deploy/k8s/{name}"))).unwrap();
    serde_yaml::Deserializer::from_str(&text)
        .map(|d| serde::Deserialize::deserialize(d).unwrap())
        .collect()
}

/// The one Job of a manifest file.
fn job(name: &str) -> Value {
    let jobs: Vec<_> = manifests(name).into_iter().filter(|d| d["kind"] == "Job").collect();
    assert_eq!(jobs.len(), 1, "{name}: one Job");
    jobs.into_iter().next().unwrap()
}

fn container(job: &Value) -> &Value {
    &job["spec"]["template"]["spec"]["containers"][0]
}

/// The container's environment, in order.
fn env_of(job: &Value) -> Vec<(String, String)> {
    container(job)["env"]
        .as_sequence()
        .unwrap()
        .iter()
        .map(|e| (e["name"].as_str().unwrap().into(), e["value"].as_str().unwrap().into()))
        .collect()
}

fn env_value(env: &[(String, String)], name: &str) -> String {
    env.iter()
        .find(|(k, _)| k == name)
        .unwrap_or_else(|| panic!("env {name}"))
        .1
        .clone()
}

/// `sh -c` and its script.
fn shell_command(job: &Value) -> String {
    let c = container(job);
    assert_eq!(c["command"], serde_yaml::from_str::<Value>("[sh, -c]").unwrap());
    c["args"][0].as_str().unwrap().to_string()
}

/// Runs a container's script as its pod would, with `overrides` of its
/// environment (the study's files and volume here) and `spacearm` on the PATH.
fn run_pod(job: &Value, overrides: &[(&str, String)], dir: &Path) -> Output {
    let mut env: Vec<(String, String)> = env_of(job);
    for (k, v) in overrides {
        match env.iter_mut().find(|(name, _)| name == k) {
            Some(e) => e.1 = v.clone(),
            None => env.push((k.to_string(), v.clone())),
        }
    }
    let bin_dir = Path::new(BIN).parent().unwrap();
    let path = format!("{}:{}", bin_dir.display(), std::env::var("PATH").unwrap_or_default());
    Command::new("sh")
        .args(["-c", &shell_command(job)])
        .envs(env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .env("PATH", path)
        .current_dir(dir)
        .output()
        .expect("sh runs")
}

#[test]
fn the_kubernetes_indexed_job_agrees_with_its_shards_and_with_one_machine() {
    let study = job("study-job.yaml");
    let merge = job("merge-job.yaml");
    let spec = &study["spec"];
    assert_eq!(spec["completionMode"], "Indexed");
    let completions = spec["completions"].as_u64().unwrap();
    let parallelism = spec["parallelism"].as_u64().unwrap();
    assert!((1..=completions).contains(&parallelism), "parallelism {parallelism}");
    assert_eq!(spec["template"]["spec"]["restartPolicy"], "Never");
    let env = env_of(&study);
    assert_eq!(
        env_value(&env, "SHARDS"),
        completions.to_string(),
        "SHARDS = completions"
    );
    assert_eq!(
        env_value(&env_of(&merge), "SHARDS"),
        completions.to_string(),
        "the merge's SHARDS"
    );
    let command = shell_command(&study);
    for part in [
        "spacearm monte-carlo \"$SCENARIO\" --runs \"$RUNS\" --seed \"$SEED\"",
        "--shard \"$JOB_COMPLETION_INDEX/$SHARDS\"",
        "--resume",
        "--out \"$STUDY_DIR/shard-$JOB_COMPLETION_INDEX\"",
    ] {
        assert!(command.contains(part), "the study command has {part}: {command}");
    }
    // Both Jobs mount the claim of the manifest where STUDY_DIR says.
    let claim = manifests("study-job.yaml")
        .into_iter()
        .find(|d| d["kind"] == "PersistentVolumeClaim")
        .expect("a claim");
    assert_eq!(claim["spec"]["accessModes"][0], "ReadWriteMany");
    for job in [&study, &merge] {
        let pod = &job["spec"]["template"]["spec"];
        assert_eq!(
            pod["volumes"][0]["persistentVolumeClaim"]["claimName"],
            claim["metadata"]["name"]
        );
        let mount = &container(job)["volumeMounts"][0];
        assert_eq!(mount["name"], pod["volumes"][0]["name"]);
        assert_eq!(
            mount["mountPath"].as_str().unwrap(),
            env_value(&env_of(job), "STUDY_DIR")
        );
    }

    // Every pod of the Job, then the merge, on a study of 2 runs per shard.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    study_file(dir);
    let runs = 2 * completions as usize;
    let seed: u64 = env_value(&env, "SEED").parse().unwrap();
    let single = one_machine(dir, runs, seed);
    let local = [
        ("SCENARIO", "study.yaml".to_string()),
        ("RUNS", runs.to_string()),
        ("THREADS", "1".into()),
        ("STUDY_DIR", dir.join("volume").display().to_string()),
    ];
    for index in 0..completions {
        let mut pod = local.to_vec();
        pod.push(("JOB_COMPLETION_INDEX", index.to_string()));
        ok(run_pod(&study, &pod, dir), &format!("pod {index}"));
    }
    ok(run_pod(&merge, &local, dir), "the merge Job");
    let merged = std::fs::read(dir.join("volume/merged/runs.csv")).unwrap();
    assert!(merged == single, "the merged runs.csv differs from the one-machine run");
}
