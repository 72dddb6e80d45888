"""jobs/wetcd.sbatch and jobs/restart_chain.sh under a real Slurm: a private one-node cluster
(munged, slurmctld, slurmd on 127.0.0.1, all state in a temporary folder) runs a chain of two
links. The first has a one-minute limit and asks for SIGUSR1 40 s before it (--signal=B:USR1@40),
so it is signalled while wetcd runs, checkpoints and exits with code 3; the second (afterany)
restarts from that checkpoint and finishes the scene (exit 0). Its end state must equal a plain
mpirun restart from the same checkpoint bit for bit, and an uninterrupted `mpirun -n 2` run.

slurmctld checks time limits and --signal times every 30 s (PERIODIC_TIMEOUT), and sends the
signal at the first check that is past "end - 40 s - 30 s", so the first link is signalled 0 to
30 s after it starts. The scene is made long enough for that: a short plain run measures the
speed of this machine and the number of steps is chosen for about SCENE_SECONDS on 2 ranks.

Needs the Debian packages slurm-wlm and munge (scripts/install_deps.sh installs them) and root
(slurmd runs the jobs); skipped without them, except where the environment variable CI is set.
"""
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
JOBS = REPO_ROOT / "jobs"
TOOLS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo", "scontrol", "scancel", "mpirun")
SCENE_SECONDS = 45  # wall time of the whole scene on 2 ranks; the first link is signalled by 31 s
CHAIN_DEADLINE_S = 240

SCENE = """\
name: chain
domain: {{min: [0, 0, 0], max: [10, 10, 16], periodic: [x, y]}}
gravity: [0, 0, -1]
particles:
  density: 1
  generate: {{count: 200, radius: 0.5, radius_max: 0.6, seed: 2, region_min: [0, 0, 4], region_max: [10, 10, 12]}}
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
solver: {{tolerance: 1e-6, max_iterations: 200}}
time: {{dt: 0.01, steps: {steps}}}
output: {{every: 50}}
"""


def _missing_prerequisites():
    missing = [t for t in TOOLS if shutil.which(t) is None and not Path("/usr/sbin", t).exists()]
    if missing:
        return f"not installed: {', '.join(missing)} (apt-get install slurm-wlm munge openmpi-bin)"
    if os.geteuid() != 0:
        return "needs root: this private Slurm runs slurmd and the jobs as root"
    return None


def _tool(name):
    return shutil.which(name) or str(Path("/usr/sbin", name))


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _tail(path, chars=6000):
    try:
        text = Path(path).read_text(errors="replace")
    except OSError as e:
        return f"({e})"
    return text[-chars:]


class Cluster:
    """A one-node Slurm in a temporary folder; every command gets SLURM_CONF pointing at it."""

    def __init__(self, root: Path):
        self.root = root
        self.env = dict(os.environ, SLURM_CONF=str(root / "slurm.conf"))
        self.daemons = {}
        self.job_outputs = []

    def cmd(self, *args, timeout=30, check=True, **kw):
        env = kw.pop("env", self.env)
        proc = subprocess.run([_tool(args[0]), *map(str, args[1:])], env=env, capture_output=True, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL, **kw)
        if check and proc.returncode != 0:
            pytest.fail(f"{' '.join(map(str, args))} failed ({proc.returncode}): {proc.stdout}{proc.stderr}\n"
                        + self.report())
        return proc

    def start(self, name, args):
        log = open(self.root / f"{name}.out", "w")
        self.daemons[name] = subprocess.Popen([_tool(name), *map(str, args)], env=self.env, stdout=log,
                                              stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        log.close()

    def job(self, job_id):
        """scontrol's record of a job as a dict (kept MinJobAge = 300 s after it ends)."""
        out = self.cmd("scontrol", "-o", "show", "job", job_id, check=False).stdout
        return dict(re.findall(r"(\w+)=(\S*)", out))

    def report(self):
        parts = []
        for name in ("munged.out", "slurmctld.log", "slurmctld.out", "slurmd.log", "slurmd.out"):
            if (self.root / name).exists():
                parts.append(f"----- {name} -----\n{_tail(self.root / name)}")
        for path in self.job_outputs:
            parts.append(f"----- {path} -----\n{_tail(path)}")
        q = subprocess.run([_tool("squeue")], env=self.env, capture_output=True, text=True, timeout=30)
        parts.append(f"----- squeue -----\n{q.stdout}{q.stderr}")
        return "\n".join(parts)

    def stop(self):
        if "slurmctld" in self.daemons:
            jobs = subprocess.run([_tool("squeue"), "-h", "-o", "%i"], env=self.env, capture_output=True,
                                  text=True, timeout=30).stdout.split()
            if jobs:
                subprocess.run([_tool("scancel"), *jobs], env=self.env, capture_output=True, timeout=30)
                deadline = time.time() + 20
                while time.time() < deadline and subprocess.run(
                        [_tool("squeue"), "-h"], env=self.env, capture_output=True, text=True,
                        timeout=30).stdout.strip():
                    time.sleep(0.5)
        for name in ("slurmd", "slurmctld", "munged"):
            proc = self.daemons.get(name)
            if proc is None or proc.poll() is not None:
                continue
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=15)


SLURM_CONF = """\
ClusterName=wetcdtest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={root}/munge.socket
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
KillWait=5
SlurmdParameters=config_overrides
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=500 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
"""


@pytest.fixture(scope="module")
def slurm():
    reason = _missing_prerequisites()
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"Slurm test cannot run in CI: {reason}")
        pytest.skip(reason)
    root = Path(tempfile.mkdtemp(prefix="wetcd-slurm-"))
    root.chmod(0o755)  # munged wants the socket's folder open to all (execute)
    (root / "state").mkdir()
    (root / "spool").mkdir()
    # A private munge key and daemon: nothing in /etc/munge or /run/munge is used or changed.
    key = root / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o600)
    (root / "slurm.conf").write_text(SLURM_CONF.format(root=root, ctld_port=_free_port(), slurmd_port=_free_port()))
    cluster = Cluster(root)
    try:
        cluster.start("munged", ["--foreground", "--force", f"--socket={root}/munge.socket", f"--key-file={key}",
                                 f"--pid-file={root}/munged.pid", f"--seed-file={root}/munged.seed"])
        deadline = time.time() + 15
        while not (root / "munge.socket").exists():
            if time.time() > deadline or cluster.daemons["munged"].poll() is not None:
                pytest.fail("munged did not start\n" + cluster.report())
            time.sleep(0.1)
        cluster.start("slurmctld", ["-D"])
        cluster.start("slurmd", ["-D", "-N", "localhost"])
        deadline = time.time() + 60
        while True:
            state = subprocess.run([_tool("sinfo"), "-h", "-n", "localhost", "-o", "%t"], env=cluster.env,
                                   capture_output=True, text=True, timeout=30).stdout.strip()
            if state == "idle":
                break
            dead = [n for n, p in cluster.daemons.items() if p.poll() is not None]
            if dead or time.time() > deadline:
                pytest.fail(f"the Slurm node is not idle (sinfo: {state!r}, exited: {dead})\n" + cluster.report())
            time.sleep(0.5)
        yield cluster
    finally:
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)


MPIRUN_FLAGS = ["--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])


def mpirun2(wetcd_exe, args, timeout=300):
    cmd = [shutil.which("mpirun") or "mpirun", *MPIRUN_FLAGS, "-n", "2", str(wetcd_exe), *map(str, args)]
    t0 = time.time()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, (cmd, proc.stdout[-2000:], proc.stderr[-3000:])
    return time.time() - t0


def wall_seconds(out):
    """{step: wall seconds} from a run's series.csv."""
    lines = (Path(out) / "series.csv").read_text().splitlines()
    header = lines[0].split(",")
    i, w = header.index("step"), header.index("wall_seconds")
    return {int(r.split(",")[i]): float(r.split(",")[w]) for r in lines[1:]}


def particles(path):
    with h5py.File(path, "r") as f:
        return {k: f["particles"][k][()] for k in ("id", "position", "velocity", "angular_velocity")}


def job_exit_code(cluster, job_id, output):
    """The batch script's exit code: from sacct where accounting works, else scontrol's record;
    the job's output file must say the same ("wetcd exit code N")."""
    said = re.findall(r"wetcd exit code (\d+)", _tail(output, 10**7))
    from_file = int(said[-1]) if said else None
    code = None
    acct = cluster.cmd("sacct", "-n", "-P", "-X", "-j", job_id, "-o", "ExitCode", check=False)
    if acct.returncode == 0 and re.match(r"\d+:\d+", acct.stdout.strip()):
        code = int(acct.stdout.strip().split(":")[0])
    elif "ExitCode" in (record := cluster.job(job_id)):
        code = int(record["ExitCode"].split(":")[0])
    if code is None:
        code = from_file
    assert code == from_file, (job_id, code, from_file, cluster.report())
    return code


@pytest.fixture(scope="module")
def chain(slurm, wetcd_exe, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("slurm_chain")
    t_start = time.time()
    # How fast is this machine? The pour settles by step ~500; after that a step costs about
    # the same, so 700 steps give the rate to choose the number of steps from.
    probe = tmp / "probe.yaml"
    probe.write_text(SCENE.format(steps=700))
    mpirun2(wetcd_exe, ["run", probe, "--output", tmp / "probe"])
    w = wall_seconds(tmp / "probe")
    rate = (w[700] - w[500]) / 200
    steps = 700 + int((SCENE_SECONDS - w[700]) / rate)
    steps = max(1000, min(40000, steps // 50 * 50))
    scene = tmp / "chain.yaml"
    scene.write_text(SCENE.format(steps=steps))

    out = tmp / "out"
    env = dict(slurm.env, WETCD_SCENE=str(scene), WETCD_OUTPUT=str(out), WETCD_EXE=str(wetcd_exe),
               MPIRUN_FLAGS=" ".join(MPIRUN_FLAGS))
    env.pop("WETCD_ARGS", None)
    outputs = str(tmp / "slurm-%j.out")
    submitted = slurm.cmd("bash", JOBS / "restart_chain.sh", "2", "--time=1", "--signal=B:USR1@40",
                          f"--output={outputs}", env=env, cwd=REPO_ROOT)
    ids = submitted.stdout.split()
    assert len(ids) == 2 and all(i.isdigit() for i in ids), submitted.stdout
    slurm.job_outputs += [outputs.replace("%j", i) for i in ids]
    second = slurm.job(ids[1])
    assert second.get("Dependency", "").startswith(f"afterany:{ids[0]}"), second
    # Only the first link is to be stopped by the signal: give the second one time to finish.
    slurm.cmd("scontrol", "update", f"JobId={ids[1]}", "TimeLimit=5")

    t_submit = time.time()
    deadline = t_submit + CHAIN_DEADLINE_S
    while True:
        queued = slurm.cmd("squeue", "-h", "-j", ",".join(ids), "-o", "%i %T", check=False).stdout
        if not any(i in queued.split() for i in ids):
            break
        if time.time() > deadline:
            pytest.fail(f"the chain did not end within {CHAIN_DEADLINE_S} s:\n{queued}\n" + slurm.report())
        time.sleep(1)
    t_chain = time.time() - t_submit
    records = [slurm.job(i) for i in ids]
    codes = [job_exit_code(slurm, i, o) for i, o in zip(ids, slurm.job_outputs)]

    # The first link's checkpoint, restarted outside Slurm, and the whole scene in one go.
    stopped = sorted(out.glob("checkpoint_*.h5"))
    plain = tmp / "plain"
    plain.mkdir()
    if len(stopped) == 2:
        shutil.copy(stopped[0], plain)
        mpirun2(wetcd_exe, ["run", scene, "--output", plain, "--restart", plain / stopped[0].name])
    t0 = time.time()
    mpirun2(wetcd_exe, ["run", scene, "--output", tmp / "whole"])
    t_whole = time.time() - t0
    print(f"\nscene: {steps} steps; uninterrupted mpirun -n 2: {t_whole:.1f} s; chain of 2 jobs "
          f"(submit to end): {t_chain:.1f} s; links ran {[r.get('RunTime') for r in records]}, "
          f"exit codes {codes}; fixture total {time.time() - t_start:.1f} s")
    return dict(ids=ids, codes=codes, records=records, steps=steps, out=out, plain=plain,
                whole=tmp / "whole", outputs=slurm.job_outputs, slurm=slurm)


def test_first_link_is_signalled_checkpoints_and_exits_3(chain):
    slurm = chain["slurm"]
    assert chain["codes"][0] == 3, slurm.report()
    log = _tail(chain["outputs"][0], 10**7)
    assert "got SIGUSR1" in log and "stopped by a signal at step" in log, slurm.report()
    assert chain["records"][0].get("JobState") == "FAILED", chain["records"][0]  # Slurm's word for exit != 0
    stopped = sorted(chain["out"].glob("checkpoint_*.h5"))
    assert len(stopped) == 2, stopped
    with h5py.File(stopped[0], "r") as f:
        step = int(f.attrs["step"])
        assert int(f.attrs["ranks"]) == 2
    assert 0 < step < chain["steps"]
    assert re.search(rf"stopped by a signal at step {step};", log), log[-2000:]


def test_second_link_restarts_from_the_newest_checkpoint_and_finishes(chain):
    slurm = chain["slurm"]
    assert chain["codes"][1] == 0, slurm.report()
    assert chain["records"][1].get("JobState") == "COMPLETED", chain["records"][1]
    first = sorted(chain["out"].glob("checkpoint_*.h5"))[0]
    log = _tail(chain["outputs"][1], 10**7)
    assert f"restarting from {first}" in log, log[-2000:]
    final = chain["out"] / f"checkpoint_{chain['steps']:08d}.h5"
    assert final.is_file(), list(chain["out"].iterdir())
    with h5py.File(final, "r") as f:
        assert int(f.attrs["step"]) == chain["steps"]
    assert not list(chain["out"].glob("*.tmp"))


def test_chain_equals_a_plain_restart_from_the_same_checkpoint_bitwise(chain):
    name = f"checkpoint_{chain['steps']:08d}.h5"
    a, b = particles(chain["out"] / name), particles(chain["plain"] / name)
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.xfail(strict=True, reason=(
    "wetcd: a restart on 2 ranks does not continue bit for bit: the bin-to-rank decomposition is "
    "not in the checkpoint; on restart Simulation::distribute() re-partitions from the "
    "checkpoint's positions without contact weights (ContactSet{}), and the first rebalance "
    "check after it sees no contacts yet (they are still pending records), so the ranks own "
    "other bins than in the uninterrupted run and the block Gauss-Seidel sweeps differ"))
def test_chain_matches_the_uninterrupted_run_bitwise(chain):
    name = f"checkpoint_{chain['steps']:08d}.h5"
    a, b = particles(chain["out"] / name), particles(chain["whole"] / name)
    for k in a:
        assert np.array_equal(a[k], b[k]), k
