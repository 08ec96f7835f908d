#!/usr/bin/python3
"""The Slurm recipe of docs/sweeps.md on a real (one-node) Slurm.

Brings up munged, slurmctld and slurmd on localhost with everything (key, socket, slurm.conf, state, spool, logs)
in a temporary directory and ports of their own; submits study/slurm/sweep_array.sbatch as a job array over a
small sweep and the merge as a job that depends on it, exactly as docs/sweeps.md shows; runs the same sweep in one
process; and compares the two output directories file for file, byte for byte. The daemons are stopped and the
directory removed whatever happens.

Usage: slurm_sweep_test.py <rfulab binary> <source dir>. Exit 0: passed; 1: failed; 77 (ctest's SKIP_RETURN_CODE):
Slurm or munge is not installed, or its daemons could not start here (the reason and the logs are printed).
Debian 12: apt-get install slurm-wlm munge (scripts/install-deps).
"""

import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
START_TIMEOUT_S = 30  # daemons up and the node idle
RUN_TIMEOUT_S = 240  # the array and the merge
SHARDS = 4

# A sweep of 6 small jobs (one subject, 3 s of walking each): 3 moments x 2 replicates.
BASE = """name: slurm_tiny
kind: walking
seed: 21
subjects: 1
trials: 1
duration_s: 3
field: {preset: earth, dipoles: [{p_m: [0, -0.35, 0.5], moment_Am2: [0.2, 0.8, 0.5]}]}
walking: {static_s: 1, functional_s: 2, hip_abduction_s: 2, transition_s: 0.5}
"""
SWEEP = """name: slurm_tiny
base: base.yaml
seeds: 2
methods: [none, gravity]
axes:
  - key: field.dipoles[0].moment_Am2
    name: moment
    values: [[0, 0, 0], [0.2, 0.8, 0.5], [0.4, 1.6, 1.0]]
    labels: [0, 1, 2]
"""
N_JOBS = 6


class Skip(Exception):
    pass


def find_tool(name):
    path = os.environ.get("PATH", "") + os.pathsep + "/usr/sbin:/sbin:/usr/bin"
    return shutil.which(name, path=path)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tail(path, lines=15):
    try:
        with open(path, errors="replace") as f:
            text = f.read().splitlines()
    except OSError:
        return f"  ({path}: none)"
    # Debian's Slurm loads its PMIx plugins whatever MpiDefault says, and says each time that PMIx is missing.
    text = [line for line in text if "pmix" not in line.lower() and "MPI: Cannot create context" not in line]
    return "\n".join(f"  {os.path.basename(path)}: {line}" for line in text[-lines:])


class Cluster:
    """munged + slurmctld + slurmd, all under one temporary directory."""

    def __init__(self, root, tools):
        self.root = root
        self.tools = tools
        self.procs = []  # (name, Popen), in start order
        self.logs = []
        user = pwd.getpwuid(os.getuid()).pw_name
        run = os.path.join(root, "run")
        os.makedirs(run, mode=0o755)
        # munged requires every directory above its socket to be searchable by all.
        os.chmod(root, 0o711)
        os.chmod(run, 0o755)
        self.spool = os.path.join(root, "spool")
        for d in ("state", "spool", "log"):
            os.makedirs(os.path.join(root, d), mode=0o700)
        self.socket = os.path.join(run, "munge.socket")
        key = os.path.join(root, "munge.key")
        with open(os.open(key, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o400), "wb") as f:
            f.write(os.urandom(1024))
        self.conf = os.path.join(root, "slurm.conf")
        cpus = len(os.sched_getaffinity(0))  # nproc
        with open(self.conf, "w") as f:
            f.write(f"""ClusterName=rfulabtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
SlurmUser={user}
SlurmdUser={user}
AuthType=auth/munge
AuthInfo=socket={self.socket}
CredType=cred/munge
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={run}/slurmctld.pid
SlurmdPidFile={run}/slurmd.pid
SlurmctldLogFile={root}/log/slurmctld.log
SlurmdLogFile={root}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
DependencyParameters=kill_invalid_depend
MailProg=/bin/true
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs={cpus} State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
""")
        # The clients and the jobs see this Slurm only; nothing of a Slurm job the test may itself run in.
        self.env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
        self.env["SLURM_CONF"] = self.conf
        self.munged_args = [tools["munged"], "--foreground", f"--socket={self.socket}", f"--key-file={key}",
                            f"--pid-file={run}/munged.pid", f"--log-file={root}/log/munged.log",
                            f"--seed-file={root}/munged.seed"]

    def _start(self, name, args):
        log = os.path.join(self.root, "log", name + ".out")
        self.logs.append(log)
        with open(log, "w") as out:
            # A session of its own: stopping it reaches only what it started.
            p = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT,
                                 env=self.env, start_new_session=True)
        self.procs.append((name, p))
        return p

    def logs_tail(self):
        files = self.logs + [os.path.join(self.root, "log", f) for f in
                             ("munged.log", "slurmctld.log", "slurmd.log")]
        return "\n".join(tail(f) for f in files if os.path.exists(f))

    def _wait_for(self, what, ready):
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline:
            for name, p in self.procs:
                if p.poll() is not None:
                    raise Skip(f"{name} exited with status {p.returncode} while waiting for {what}")
            if ready():
                return
            time.sleep(0.25)
        raise Skip(f"{what} not within {START_TIMEOUT_S} s")

    def start(self):
        self._start("munged", self.munged_args)
        self._wait_for("munged's socket", lambda: os.path.exists(self.socket))
        self._start("slurmctld", [self.tools["slurmctld"], "-D", "-f", self.conf])
        self._start("slurmd", [self.tools["slurmd"], "-D", "-f", self.conf, "-N", "localhost"])

        def idle():
            try:
                r = subprocess.run([self.tools["sinfo"], "-h", "-n", "localhost", "-o", "%t"], env=self.env,
                                   capture_output=True, text=True, timeout=10)
            except subprocess.TimeoutExpired:
                return False
            return r.returncode == 0 and r.stdout.strip() == "idle"

        self._wait_for("the node 'localhost' idle in sinfo", idle)

    def stop(self):
        """Cancels what is still queued or running; SIGTERM to each daemon's session, newest first (SIGKILL after
        15 s)."""
        if any(name == "slurmctld" and p.poll() is None for name, p in self.procs):
            try:
                subprocess.run([self.tools["scancel"], "--full", "--quiet", "--partition=test"], env=self.env,
                               capture_output=True, timeout=20)
            except subprocess.TimeoutExpired:
                pass
        # slurmstepd (outside slurmd's session) keeps a socket <node>_<job>.<step> in the spool until it ends.
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and any(re.search(r"_\d+\.\d+$", f) for f in os.listdir(self.spool)):
            time.sleep(0.25)
        for name, p in reversed(self.procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
                try:
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    print(f"{name} ignored SIGTERM; killing it", flush=True)
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
            # Anything the daemon left in its session (slurmscriptd, a slurmstepd).
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def compare_trees(a, b):
    """Relative paths present in a or b whose bytes differ (or that only one has)."""
    def files(root):
        out = set()
        for d, _, names in os.walk(root):
            out.update(os.path.relpath(os.path.join(d, n), root) for n in names)
        return out

    fa, fb = files(a), files(b)
    bad = sorted(fa ^ fb)
    for rel in sorted(fa & fb):
        with open(os.path.join(a, rel), "rb") as x, open(os.path.join(b, rel), "rb") as y:
            if x.read() != y.read():
                bad.append(rel)
    return sorted(bad), sorted(fa & fb)


def job_states(tools, env, job_id):
    """(job or array task, JobState, ExitCode and Reason) of a job, or of each task of an array."""
    r = subprocess.run([tools["scontrol"], "-o", "show", "job", job_id], env=env, capture_output=True, text=True)
    states = []
    for line in r.stdout.splitlines():
        f = dict(kv.split("=", 1) for kv in line.split() if "=" in kv)
        task = f.get("ArrayTaskId")
        name = f"array task {task}" if task else f"job {f.get('JobId')} ({f.get('JobName')})"
        states.append((name, f.get("JobState"), f"ExitCode={f.get('ExitCode')} Reason={f.get('Reason')}"))
    return sorted(states)


def run_test(cluster, rfulab, source_dir, work):
    tools = cluster.tools
    env = dict(cluster.env)
    env["PATH"] = os.path.dirname(os.path.abspath(rfulab)) + os.pathsep + env.get("PATH", "")
    for name, text in (("base.yaml", BASE), ("sweep.yaml", SWEEP)):
        with open(os.path.join(work, name), "w") as f:
            f.write(text)
    script = os.path.join(source_dir, "study", "slurm", "sweep_array.sbatch")

    # The recipe of docs/sweeps.md: the array, then the merge once every task succeeded. --cpus-per-task=1
    # (the script asks for 4) fits the array on a small machine.
    sub = subprocess.run([tools["sbatch"], "--parsable", f"--array=1-{SHARDS}", "--cpus-per-task=1",
                          "--output=slurm-%A_%a.out", script, "sweep.yaml", "sharded", str(SHARDS)],
                         cwd=work, env=env, capture_output=True, text=True)
    if sub.returncode != 0:
        print(f"FAIL: sbatch of the array: {sub.stderr.strip()}")
        return False
    array_id = sub.stdout.strip().split(";")[0]
    merge = subprocess.run([tools["sbatch"], "--parsable", f"--dependency=afterok:{array_id}",
                            "--output=merge-%j.out", "--wrap", "rfulab sweep sweep.yaml --out sharded --merge"],
                           cwd=work, env=env, capture_output=True, text=True)
    if merge.returncode != 0:
        print(f"FAIL: sbatch of the merge: {merge.stderr.strip()}")
        return False
    merge_id = merge.stdout.strip().split(";")[0]
    # Meanwhile the reference: the same sweep in one process.
    whole = subprocess.run([rfulab, "sweep", "sweep.yaml", "--out", "whole", "--jobs", "1"], cwd=work, env=env,
                           capture_output=True, text=True)
    # Until both have left the queue (polled: sbatch --wait polls at 2, 10, 42 s, which would triple the time).
    deadline = time.monotonic() + RUN_TIMEOUT_S
    while subprocess.run([tools["squeue"], "-h", "-o", "%i", "-j", f"{array_id},{merge_id}"], env=env,
                         capture_output=True, text=True, timeout=30).stdout.strip():
        if time.monotonic() > deadline:
            print(f"FAIL: the array and its merge not done within {RUN_TIMEOUT_S} s")
            return False
        time.sleep(0.5)

    # How each ended (a failed task cancels the merge: DependencyParameters=kill_invalid_depend).
    states = job_states(tools, env, array_id) + job_states(tools, env, merge_id)
    ok = len(states) == SHARDS + 1 and all(st == "COMPLETED" for _, st, _ in states)
    if not ok:
        print("FAIL: not every Slurm job completed: " +
              "; ".join(f"{name} {st} ({detail})" for name, st, detail in states))
    if whole.returncode != 0:
        print(f"FAIL: the single-process sweep exited {whole.returncode}: {whole.stderr.strip()}")
        ok = False
    if not ok:
        for f in sorted(f for f in os.listdir(work) if f.endswith(".out")):
            print(tail(os.path.join(work, f)))
        return False

    # Every job came through the array, the merge wrote the results, and they equal one run's bytes.
    with open(os.path.join(work, "sharded", "results.csv")) as f:
        jobs = {line.split(",", 1)[0] for line in f.read().splitlines()[1:]}
    if len(jobs) != N_JOBS:
        print(f"FAIL: sharded/results.csv has {len(jobs)} jobs, expected {N_JOBS}")
        return False
    bad, same = compare_trees(os.path.join(work, "sharded"), os.path.join(work, "whole"))
    if bad:
        print(f"FAIL: the Slurm array's merge differs from the single-process sweep in: {', '.join(bad)}")
        return False
    print(f"ok: {SHARDS} array tasks (Slurm job {array_id}) and the merge (job {merge_id}) equal the "
          f"single-process sweep in all {len(same)} files ({', '.join(f for f in same if '/' not in f)}, jobs/*)")
    return True


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    rfulab, source_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    tools = {n: find_tool(n) for n in ("munged", "slurmctld", "slurmd", "sbatch", "sinfo", "squeue", "scontrol",
                                       "scancel")}
    missing = [n for n, p in tools.items() if p is None]
    if missing:
        print(f"SKIP: {', '.join(missing)} not installed (Debian: apt-get install slurm-wlm munge; "
              "scripts/install-deps installs them)")
        return SKIP
    root = tempfile.mkdtemp(prefix="rfulab-slurm-", dir="/tmp" if os.path.isdir("/tmp") else None)
    cluster = None
    try:
        cluster = Cluster(root, tools)
        try:
            cluster.start()
        except (Skip, OSError) as e:
            print(f"SKIP: Slurm could not start here: {e}\n{cluster.logs_tail()}")
            return SKIP
        work = os.path.join(root, "work")
        os.mkdir(work)
        t0 = time.monotonic()
        ok = run_test(cluster, rfulab, source_dir, work)
        if not ok:
            print(cluster.logs_tail())
        print(f"(the array, its merge and the single-process sweep: {time.monotonic() - t0:.1f} s)")
        return 0 if ok else 1
    finally:
        if cluster is not None:
            cluster.stop()
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
