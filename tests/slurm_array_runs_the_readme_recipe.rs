//! Its own test binary, not a module of `tests/it/`: an external harness.
//! It starts a Slurm cluster of root daemons whose PIDs it owns and whose
//! bounded waits (`START_TIMEOUT`, `ARRAY_TIMEOUT`) were measured with the
//! array's tasks alone on the cores, so it does not share its process and
//! cores with the rest of the suite.
//!
//! The Slurm recipe of docs/sweeps.md, run on a real Slurm: the test starts a
//! single-node cluster on localhost from Debian's packages (`munged`,
//! `slurmctld`, `slurmd`, with a `slurm.conf` it writes into a temporary
//! folder), submits the documented job-array script with `sbatch --wait`
//! (a small sweep file in place of the built-in sweep it names), runs the
//! documented collect line, and checks that the table equals the same
//! sweep run in one process, with every run executed exactly once across the
//! array's tasks. The daemons are the test's own children, stopped by their
//! PIDs when the test ends, failed or not (and, under `setpriv --pdeathsig`,
//! with the test process if it is killed).
//!
//! The array has a step (`--array=1-5:2`, ids 1, 3, 5), so Slurm's own
//! array variables must map to shards 1-3 of 3; two more tests give the
//! binary those variables without Slurm: every task of `--array=1-7:2` runs
//! its own shard, and an id off the grid or of a list array is refused.
//!
//! Slurm needs root (its daemons run as root here) and the packages
//! (`.ci/run` installs them): without them the test says why and passes,
//! except under `CI=true`, where it fails.

use std::fs::File;
use std::io::{Read, Write};
use std::net::TcpListener;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant, SystemTime};

/// The study: 2 stiffnesses x 3 tilts = 6 runs of a 0.2 s wipe at the
/// shipped speed (0.3 m/s over 60 mm), long enough for the force metrics
/// after the 0.1 s transient.
const SWEEP: &str = r#"
base = "tuned/wipe_dynamic"
[grid]
"task.duration_s" = [0.2]
"task.end_m" = [[0.04, 0.37, 0.6]]
"wall.stiffness_n_per_m" = [1e5, 3e5]
"wall.tilt_deg" = [0.0, 10.0, 20.0]
"#;
/// Runs of [`SWEEP`].
const RUNS: usize = 6;
/// The array replacing the recipe's `--array=1-8`: a step, so ids 1, 3, 5.
const ARRAY: &str = "1-5:2";
/// The array's task ids.
const TASK_IDS: [usize; 3] = [1, 3, 5];
// Each shard then holds RUNS / 3 runs.
const _: () = assert!(RUNS.is_multiple_of(TASK_IDS.len()));

/// Bound on the cluster's start (daemons up, the node idle), s: measured
/// at about 1 s on a 2-core machine; 60 s covers a loaded CI runner.
const START_TIMEOUT: Duration = Duration::from_secs(60);
/// Bound on the array's run, s: measured at about 15 s (three tasks of two
/// 0.2 s wipes each, Slurm's scheduling passes and `sbatch --wait`'s 2 s
/// polls); 300 s covers a loaded CI runner.
const ARRAY_TIMEOUT: Duration = Duration::from_secs(300);
/// Bound on one client command (`sinfo`, `squeue`, `scancel`, a sweep in one
/// process), s: each takes well under a second; a hung daemon must not hang
/// the test.
const COMMAND_TIMEOUT: Duration = Duration::from_secs(120);
/// Bound on a daemon's exit after SIGTERM (then SIGKILL), s: they exit in
/// well under a second.
const STOP_TIMEOUT: Duration = Duration::from_secs(10);
/// Node CPUs declared to Slurm: two of the recipe's 2-CPU tasks at a time,
/// so shards run at the same time into one folder as they do on a cluster
/// (`SlurmdParameters=config_overrides` lets the declaration exceed a
/// 2-core machine).
const NODE_CPUS: usize = 4;
/// The partition the test's `slurm.conf` declares.
const PARTITION: &str = "debug";

/// Where Slurm cannot run: say so and pass, or fail under `CI=true`.
fn unavailable(why: &str) {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("CI=true and Slurm cannot run here: {why}");
    }
    // Straight to stderr, past the test harness's capture: a skip is seen.
    let _ = writeln!(std::io::stderr(), "skipped: Slurm cannot run here: {why}");
}

/// The path of tool `name` on PATH or in the sbin folders a non-root PATH
/// may lack.
fn tool(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/usr/local/sbin", "/sbin"].map(PathBuf::from))
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// Whether this process runs as root (its effective uid, the second of
/// `/proc/self/status`'s `Uid:` fields).
fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status").is_ok_and(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("Uid:"))
            .and_then(|ids| ids.split_whitespace().nth(1).map(|uid| uid == "0"))
            .unwrap_or(false)
    })
}

/// Two distinct free TCP ports on 127.0.0.1 (the OS's choice, both held
/// until both are known, then released for the daemons).
fn free_ports() -> (u16, u16) {
    let bind = || TcpListener::bind("127.0.0.1:0").expect("a local port");
    let (a, b) = (bind(), bind());
    let port = |l: &TcpListener| l.local_addr().expect("a bound address").port();
    (port(&a), port(&b))
}

/// Waits for `child` at most `limit`; kills it (SIGKILL) after that.
fn wait_bounded(child: &mut Child, limit: Duration) -> Option<ExitStatus> {
    let deadline = Instant::now() + limit;
    loop {
        if let Ok(Some(status)) = child.try_wait() {
            return Some(status);
        }
        if Instant::now() >= deadline {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Runs `cmd` for at most `limit`: its exit status and stdout + stderr
/// (kept in `log`), or `None` when it could not start (the text says why)
/// or had to be killed. Never panics, so [`Cluster`]'s drop may use it.
fn run_bounded(cmd: &mut Command, log: &Path, limit: Duration) -> (Option<ExitStatus>, String) {
    let spawned = File::create(log).and_then(|out| {
        cmd.stdin(Stdio::null())
            .stdout(out.try_clone()?)
            .stderr(out)
            .spawn()
    });
    match spawned {
        Ok(mut child) => {
            let status = wait_bounded(&mut child, limit);
            (status, std::fs::read_to_string(log).unwrap_or_default())
        }
        Err(e) => (None, format!("{cmd:?}: {e}")),
    }
}

/// The last lines of a log, for a failure's message.
fn tail(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    format!(
        "--- {} ---\n{}",
        path.display(),
        lines[lines.len().saturating_sub(15)..].join("\n")
    )
}

/// A single-node Slurm on localhost in a folder of its own; dropping it
/// cancels its jobs and stops its daemons by their PIDs.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// Started daemons, in start order: (name, process).
    daemons: Vec<(&'static str, Child)>,
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd in `dir` and waits (bounded)
    /// until the node is idle; the error says what failed, with its log.
    fn start(dir: &Path) -> Result<Cluster, String> {
        let need = |name: &str| tool(name).ok_or_else(|| format!("no {name} (package missing)"));
        let (munged, ctld, slurmd) = (need("munged")?, need("slurmctld")?, need("slurmd")?);
        for client in ["sbatch", "sinfo", "squeue", "scancel"] {
            need(client)?;
        }
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
            daemons: Vec::new(),
        };
        for sub in ["state", "spool"] {
            std::fs::create_dir_all(dir.join(sub)).map_err(|e| e.to_string())?;
        }
        // A fresh munge key: 1024 random bytes, readable by root only.
        let key = dir.join("munge.key");
        let mut bytes = vec![0u8; 1024];
        File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut bytes))
            .map_err(|e| format!("/dev/urandom: {e}"))?;
        std::fs::write(&key, &bytes).unwrap();
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600)).unwrap();
        let socket = dir.join("munge.socket");
        // `--force`: munged's checks of its folders' owners and modes (made
        // for /etc/munge and /run/munge) warn instead of refusing a temporary
        // folder. Every path is in `dir`: the machine's own munge, if any, is
        // untouched.
        let file = |flag: &str, name: &str| format!("--{flag}={}", dir.join(name).display());
        let munge_args = [
            "--foreground".to_string(),
            "--force".to_string(),
            file("socket", "munge.socket"),
            file("key-file", "munge.key"),
            file("log-file", "munged.log"),
            file("pid-file", "munged.pid"),
            file("seed-file", "munged.seed"),
        ];
        cluster.spawn("munged", &munged, &munge_args)?;
        cluster.wait_for(|| socket.exists(), "munged's socket", "munged.out")?;

        let (ctld_port, slurmd_port) = free_ports();
        let d = dir.display();
        // Every file of the cluster in `dir`; root runs the daemons and the
        // jobs; no cgroups, accounting or MPI (none exist in a container).
        // `CR_Core`: cores are the only resource, else each job takes the
        // node's whole memory and the tasks run one at a time. `MinJobAge=4`
        // (s a finished job is kept): `sbatch --wait` polls every
        // min(MinJobAge / 2, 32) s, so 2 s here (the default 300 s made a 6 s
        // array take 42 s, measured).
        std::fs::write(
            &cluster.conf,
            format!(
                "ClusterName=dynimptest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket}
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=4
NodeName=dynimp NodeHostname=localhost NodeAddr=127.0.0.1 CPUs={NODE_CPUS} State=UNKNOWN
PartitionName={PARTITION} Nodes=ALL Default=YES State=UP
",
                socket = socket.display()
            ),
        )
        .unwrap();
        let conf = cluster.conf.clone();
        let conf_text = conf.display().to_string();
        cluster.spawn("slurmctld", &ctld, &["-D", "-f", &conf_text])?;
        // `-N`: the node's name, whatever the host is called.
        cluster.spawn("slurmd", &slurmd, &["-D", "-N", "dynimp", "-f", &conf_text])?;
        let sinfo_log = dir.join("sinfo.out");
        let idle = || {
            let (status, text) = run_bounded(
                client(&conf, "sinfo").args(["-h", "-o", "%T"]),
                &sinfo_log,
                COMMAND_TIMEOUT,
            );
            status.is_some_and(|s| s.success()) && text.trim() == "idle"
        };
        cluster.wait_for(idle, "the node idle in sinfo", "slurmctld.log")?;
        Ok(cluster)
    }

    /// Starts daemon `name`, `program` with `args` (its output in
    /// `NAME.out`), and keeps it. Under util-linux's `setpriv --pdeathsig`
    /// when there is one, so a test process killed before its drop (Ctrl-C)
    /// still takes the daemon with it.
    fn spawn(
        &mut self,
        name: &'static str,
        program: &Path,
        args: &[impl AsRef<std::ffi::OsStr>],
    ) -> Result<(), String> {
        let mut cmd = match tool("setpriv") {
            Some(setpriv) => {
                let mut c = Command::new(setpriv);
                c.args(["--pdeathsig", "TERM", "--"]).arg(program);
                c
            }
            None => Command::new(program),
        };
        let out = File::create(self.dir.join(format!("{name}.out"))).unwrap();
        let child = cmd
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(out.try_clone().unwrap())
            .stderr(out)
            .spawn()
            .map_err(|e| format!("{name}: {e}"))?;
        self.daemons.push((name, child));
        Ok(())
    }

    /// Polls `ready` until [`START_TIMEOUT`]; fails early when a daemon
    /// exited, with the daemons' logs and `log`.
    fn wait_for(&mut self, ready: impl Fn() -> bool, what: &str, log: &str) -> Result<(), String> {
        let deadline = Instant::now() + START_TIMEOUT;
        loop {
            if ready() {
                return Ok(());
            }
            let exited = self
                .daemons
                .iter_mut()
                .find_map(|(name, c)| c.try_wait().ok().flatten().map(|s| format!("{name} {s}")));
            if exited.is_some() || Instant::now() >= deadline {
                let logs: Vec<String> = ["munged.out", "slurmctld.out", "slurmd.out", log]
                    .iter()
                    .map(|l| tail(&self.dir.join(l)))
                    .collect();
                return Err(format!(
                    "no {what} after {:.0?} ({}):\n{}",
                    START_TIMEOUT,
                    exited.unwrap_or_else(|| "daemons running".into()),
                    logs.join("\n")
                ));
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// A Slurm client command on this cluster (see [`client`]).
    fn client(&self, name: &str) -> Command {
        client(&self.conf, name)
    }
}

/// Slurm client `name` on the cluster of `conf` only: the caller's Slurm
/// variables removed (the test may itself run in a Slurm job).
fn client(conf: &Path, name: &str) -> Command {
    let mut cmd = Command::new(tool(name).unwrap_or_else(|| PathBuf::from(name)));
    for (var, _) in std::env::vars_os() {
        let v = var.to_string_lossy();
        if v.starts_with("SLURM_") || v.starts_with("SBATCH_") {
            cmd.env_remove(&var);
        }
    }
    cmd.env("SLURM_CONF", conf);
    cmd
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Jobs first (their slurmstepd outlives slurmd), then the daemons in
        // reverse start order: SIGTERM by PID, SIGKILL after STOP_TIMEOUT.
        if self.daemons.iter().any(|(name, _)| *name == "slurmctld") {
            let log = self.dir.join("scancel.out");
            let _ = run_bounded(
                self.client("scancel").args(["--partition", PARTITION]),
                &log,
                STOP_TIMEOUT,
            );
            let deadline = Instant::now() + STOP_TIMEOUT;
            while Instant::now() < deadline {
                let (status, jobs) = run_bounded(
                    self.client("squeue").args(["-h", "-o", "%i"]),
                    &self.dir.join("squeue.out"),
                    STOP_TIMEOUT,
                );
                if !status.is_some_and(|s| s.success()) || jobs.trim().is_empty() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        for (_, child) in self.daemons.iter_mut().rev() {
            // Without a `kill` program, SIGKILL at once.
            let termed = Command::new("kill")
                .args(["-TERM", &child.id().to_string()])
                .status()
                .is_ok_and(|s| s.success());
            let grace = if termed { STOP_TIMEOUT } else { Duration::ZERO };
            if wait_bounded(child, grace).is_none() && termed {
                eprintln!("a daemon (PID {}) ignored SIGTERM: killed", child.id());
            }
        }
    }
}

/// The documented recipe's file, from the crate's root.
const RECIPE_DOC: &str = "docs/sweeps.md";

/// The job-array script of [`RECIPE_DOC`] and its collect line (the
/// `dynimp sweep` line of the block that runs `sbatch`), from its fenced
/// code blocks.
fn documented_recipe() -> (String, String) {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(RECIPE_DOC))
        .unwrap_or_else(|e| panic!("{RECIPE_DOC}: {e}"));
    let blocks: Vec<&str> = doc
        .split("```")
        .skip(1)
        .step_by(2)
        .map(|b| b.split_once('\n').map_or("", |(_, body)| body))
        .collect();
    let script = blocks
        .iter()
        .find(|b| b.contains("#SBATCH --array="))
        .unwrap_or_else(|| panic!("{RECIPE_DOC}: no job-array script (#SBATCH --array=)"));
    let arrays = script
        .lines()
        .filter(|l| l.starts_with("#SBATCH --array="))
        .count();
    assert_eq!(
        arrays, 1,
        "{RECIPE_DOC}: the script's --array lines:\n{script}"
    );
    let collect = blocks
        .iter()
        .filter(|b| b.lines().any(|l| l.starts_with("sbatch ")))
        .flat_map(|b| b.lines())
        .find(|l| l.starts_with("dynimp sweep "))
        .unwrap_or_else(|| panic!("{RECIPE_DOC}: no collect line (dynimp sweep) beside `sbatch`"));
    (script.to_string(), collect.to_string())
}

/// The recipe for this test: on its `dynimp sweep` lines the documented
/// sweep and output folder (whole words, read from the script's
/// `dynimp sweep SWEEP --out DIR` line) replaced by `sweep` and `out`, and
/// its `--array=` by [`ARRAY`]; nothing else changes.
fn substituted(text: &str, doc_sweep: &str, doc_out: &str, sweep: &Path, out: &Path) -> String {
    let (sweep, out) = (sweep.display().to_string(), out.display().to_string());
    text.lines()
        .map(|l| {
            if l.strip_prefix("#SBATCH --array=").is_some() {
                format!("#SBATCH --array={ARRAY}")
            } else if l.starts_with("dynimp sweep ") {
                l.split(' ')
                    .map(|w| match w {
                        w if w == doc_sweep => sweep.as_str(),
                        w if w == doc_out => out.as_str(),
                        w => w,
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// `FILE --out DIR` of the script's `dynimp sweep` line.
fn sweep_and_out(script: &str) -> (String, String) {
    let line = script
        .lines()
        .find(|l| l.starts_with("dynimp sweep "))
        .unwrap_or_else(|| panic!("{RECIPE_DOC}: the script runs no `dynimp sweep`"));
    let words: Vec<&str> = line.split_whitespace().collect();
    let out = words
        .iter()
        .position(|w| *w == "--out")
        .and_then(|i| words.get(i + 1))
        .unwrap_or_else(|| panic!("{RECIPE_DOC}: the script's sweep has no --out"));
    (words[2].to_string(), out.to_string())
}

/// One task's report line: (shard index, shard count, runs in the shard,
/// ran, already finished), from `FILE: T runs (shard I/N: K runs); ran R,
/// S already finished`.
fn shard_report(text: &str) -> Option<(usize, usize, usize, usize, usize)> {
    let line = text.lines().find(|l| l.contains(" ran "))?;
    let (_, shard) = line.split_once("(shard ")?;
    let (i, rest) = shard.split_once('/')?;
    let (n, rest) = rest.split_once(": ")?;
    let (k, rest) = rest.split_once(" runs); ran ")?;
    let (r, rest) = rest.split_once(", ")?;
    let s = rest.split_whitespace().next()?;
    Some((
        i.parse().ok()?,
        n.parse().ok()?,
        k.parse().ok()?,
        r.parse().ok()?,
        s.parse().ok()?,
    ))
}

/// The run folders of a sweep folder: (run id, summary.json's mtime),
/// sorted; a folder without a summary (a staging folder left) fails.
fn finished(dir: &Path) -> Vec<(String, SystemTime)> {
    let entries = std::fs::read_dir(dir.join("runs"))
        .unwrap_or_else(|e| panic!("{}/runs: {e}", dir.display()));
    let mut runs: Vec<_> = entries
        .flatten()
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let t = std::fs::metadata(e.path().join("summary.json"))
                .and_then(|m| m.modified())
                .unwrap_or_else(|err| panic!("{name}: no summary.json: {err}"));
            (name, t)
        })
        .collect();
    runs.sort();
    runs
}

/// `dynimp` on a PATH holding the built binary first, as a user's shell
/// has it (the documented recipe calls `dynimp`).
fn path_with_dynimp() -> std::ffi::OsString {
    let bin = Path::new(env!("CARGO_BIN_EXE_dynimp")).parent().unwrap();
    let rest = std::env::var_os("PATH").unwrap_or_default();
    std::env::join_paths(std::iter::once(bin.to_path_buf()).chain(std::env::split_paths(&rest)))
        .unwrap()
}

#[test]
fn the_documented_job_array_gives_the_one_process_table() {
    if !is_root() {
        return unavailable("not root (slurmd starts jobs as their user and needs root)");
    }
    let tmp = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let cluster = match Cluster::start(&tmp.path().join("slurm")) {
        Ok(c) => c,
        Err(why) => return unavailable(&why),
    };
    eprintln!("Slurm up in {:.1?}", t0.elapsed());

    let sweep = tmp.path().join("study.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let out = tmp.path().join("study");
    let (script, collect) = documented_recipe();
    let (doc_sweep, doc_out) = sweep_and_out(&script);
    // A binary user has no sweep files: the recipe names a built-in sweep.
    let builtin = doc_sweep
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_');
    assert!(
        builtin,
        "{RECIPE_DOC}: the script sweeps `{doc_sweep}`, not a built-in sweep's name"
    );
    let collect_words: Vec<&str> = collect.split_whitespace().collect();
    assert!(
        collect_words.get(2) == Some(&doc_sweep.as_str())
            && collect_words.contains(&doc_out.as_str()),
        "{RECIPE_DOC}: the collect line `{collect}` is not the script's sweep {doc_sweep} --out {doc_out}"
    );
    let script = substituted(&script, &doc_sweep, &doc_out, &sweep, &out);
    let collect = substituted(&collect, &doc_sweep, &doc_out, &sweep, &out);
    let script_file = tmp.path().join("study.sh");
    std::fs::write(&script_file, &script).unwrap();

    // The array, in the test's folder (so its `slurm-JOB_TASK.out` land there).
    let t1 = Instant::now();
    let sbatch_log = tmp.path().join("sbatch.out");
    let (status, text) = run_bounded(
        cluster
            .client("sbatch")
            .args(["--wait", "--parsable"])
            .arg(&script_file)
            .current_dir(tmp.path())
            .env("PATH", path_with_dynimp()),
        &sbatch_log,
        ARRAY_TIMEOUT,
    );
    let job = text
        .lines()
        .next()
        .unwrap_or("")
        .split(';')
        .next()
        .unwrap_or("")
        .trim();
    let task_logs: Vec<(usize, PathBuf)> = TASK_IDS
        .iter()
        .map(|id| (*id, tmp.path().join(format!("slurm-{job}_{id}.out"))))
        .collect();
    let context = || {
        let mut logs: Vec<String> = task_logs.iter().map(|(_, p)| tail(p)).collect();
        logs.push(tail(&cluster.dir.join("slurmctld.log")));
        logs.push(tail(&cluster.dir.join("slurmd.log")));
        format!("script:\n{script}\nsbatch: {text}\n{}", logs.join("\n"))
    };
    assert!(
        status.is_some_and(|s| s.success()),
        "sbatch --wait: {status:?} (None: not done within {ARRAY_TIMEOUT:?})\n{}",
        context()
    );
    eprintln!(
        "array of {} tasks done in {:.1?}",
        TASK_IDS.len(),
        t1.elapsed()
    );

    // Every run executed exactly once: each task ran its whole shard and
    // nothing else, and the shards are 1..=3 of 3, one per task.
    let mut shards = Vec::new();
    let mut ran = 0;
    for (id, log) in &task_logs {
        let text = std::fs::read_to_string(log).unwrap_or_default();
        let (i, n, k, r, s) = shard_report(&text)
            .unwrap_or_else(|| panic!("task {id}: no shard report\n{}", context()));
        // Shard I of N holds the runs k with k mod N = I - 1: RUNS / N each.
        let per_shard = RUNS / TASK_IDS.len();
        assert_eq!(
            (n, k, r, s),
            (TASK_IDS.len(), per_shard, per_shard, 0),
            "task {id}: {text}"
        );
        shards.push(i);
        ran += r;
    }
    shards.sort();
    let every: Vec<usize> = (1..=TASK_IDS.len()).collect();
    assert_eq!(shards, every, "the tasks' shards\n{}", context());
    assert_eq!(ran, RUNS, "runs executed across the tasks\n{}", context());
    let runs = finished(&out);
    assert_eq!(runs.len(), RUNS, "run folders (staging left?): {runs:?}");

    // The documented collect pass: reruns nothing, (re)writes the table.
    let (status, text) = run_bounded(
        Command::new("bash")
            .arg("-c")
            .arg(&collect)
            .current_dir(tmp.path())
            .env("PATH", path_with_dynimp())
            .env_remove("SLURM_ARRAY_TASK_ID"),
        &tmp.path().join("collect.out"),
        COMMAND_TIMEOUT,
    );
    assert!(status.is_some_and(|s| s.success()), "{collect}: {text}");
    assert!(
        text.contains(&format!("ran 0, {RUNS} already finished")),
        "{collect}: {text}"
    );
    assert_eq!(finished(&out), runs, "the collect pass rewrote a run");

    // The same sweep in one process.
    let whole = tmp.path().join("whole");
    let (status, text) = run_bounded(
        Command::new(env!("CARGO_BIN_EXE_dynimp"))
            .arg("sweep")
            .arg(&sweep)
            .arg("--out")
            .arg(&whole)
            .args(["--jobs", "2"])
            .env_remove("SLURM_ARRAY_TASK_ID"),
        &tmp.path().join("whole.out"),
        COMMAND_TIMEOUT,
    );
    assert!(status.is_some_and(|s| s.success()), "{text}");
    assert!(
        text.contains(&format!("ran {RUNS}, 0 already finished")),
        "{text}"
    );
    let read = |dir: &Path, file: &str| {
        std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}/{file}: {e}", dir.display()))
    };
    let table = String::from_utf8(read(&out, "results.csv")).unwrap();
    assert_eq!(table.lines().count(), RUNS + 1, "{table}");
    // The tables hold no wall time (a time differs between processes), so
    // the table of the array must be the one process's, byte for byte.
    assert!(!table.contains("wall_time"), "{table}");
    for file in ["results.csv", "results.jsonl"] {
        let text = |dir: &Path| String::from_utf8(read(dir, file)).unwrap();
        assert_eq!(
            text(&out),
            text(&whole),
            "{file}: the array's, then one process's"
        );
    }
    let ids =
        |runs: &[(String, SystemTime)]| runs.iter().map(|(id, _)| id.clone()).collect::<Vec<_>>();
    assert_eq!(ids(&runs), ids(&finished(&whole)));
    for (id, _) in &runs {
        let trace = |dir: &Path| read(&dir.join("runs").join(id), "trace.csv");
        assert!(trace(&out) == trace(&whole), "run {id}: the traces differ");
    }
}

/// `dynimp sweep` of [`SWEEP`] into `out` with Slurm's array variables
/// `[ID, MIN, MAX, STEP, COUNT]` as Slurm 22.05 sets them (measured: for
/// `--array=1-7:2` task 3 is `[3, 1, 7, 2, 4]`; for `--array=1,3,8` task 3 is
/// `[3, 1, 8, 1, 3]`).
fn sweep_as_task(dir: &Path, out: &Path, vars: [usize; 5]) -> std::process::Output {
    let sweep = dir.join("study.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_dynimp"));
    for (var, value) in ["ID", "MIN", "MAX", "STEP", "COUNT"].iter().zip(vars) {
        cmd.env(format!("SLURM_ARRAY_TASK_{var}"), value.to_string());
    }
    cmd.arg("sweep")
        .arg(&sweep)
        .arg("--out")
        .arg(out)
        .args(["--jobs", "1"])
        .output()
        .unwrap()
}

#[test]
fn every_task_of_a_stepped_array_runs_its_own_shard() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("study");
    let mut ran = 0;
    // `--array=1-7:2`: ids 1, 3, 5, 7, shards 1-4 of 4.
    for (n, id) in [1, 3, 5, 7].into_iter().enumerate() {
        let o = sweep_as_task(tmp.path(), &out, [id, 1, 7, 2, 4]);
        let text = String::from_utf8_lossy(&o.stdout);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "task {id}: {err}");
        let (i, count, k, r, _) = shard_report(&text).unwrap_or_else(|| panic!("{text}"));
        // Shard I of 4 holds the runs k < RUNS with k mod 4 = I - 1.
        let planned = (0..RUNS).filter(|k| k % 4 == n).count();
        assert_eq!(
            (i, count, k, r),
            (n + 1, 4, planned, planned),
            "task {id}: {text}"
        );
        ran += r;
    }
    assert_eq!(ran, RUNS);
    assert_eq!(finished(&out).len(), RUNS);
}

#[test]
fn a_task_off_the_step_grid_or_of_a_list_is_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    // Id 4 of `--array=1-7:2`; id 3 of `--array=1,3,8`.
    for (vars, named) in [
        ([4, 1, 7, 2, 4], "SLURM_ARRAY_TASK_ID=4"),
        ([3, 1, 8, 1, 3], "SLURM_ARRAY_TASK_MAX=8"),
    ] {
        let out = tmp.path().join(format!("task-{}", vars[0]));
        let o = sweep_as_task(tmp.path(), &out, vars);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{vars:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(named), "{named} not in: {err}");
        assert!(!out.join("runs").exists(), "{vars:?} ran: {err}");
    }
}
