"""A real one-node Slurm cluster on localhost for the tests: munged, slurmctld and slurmd started as the
user that runs the tests, with their configuration, key, state and logs in a temporary directory, on
free ports, and always stopped at the end. Needs Debian's slurm-wlm and munge."""
import os
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

DAEMONS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "scontrol")


def missing_programs() -> list:
    return [name for name in DAEMONS if shutil.which(name) is None and not Path("/usr/sbin", name).exists()]


def _program(name: str) -> str:
    return shutil.which(name) or str(Path("/usr/sbin", name))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LocalSlurm:
    def __init__(self, root: Path, cpus: int = 2):
        self.root = root
        self.cpus = cpus
        self.env = dict(os.environ)
        self.env["SLURM_CONF"] = str(root / "slurm.conf")

    def start(self, timeout_s: float = 30.0) -> None:
        root = self.root
        for sub in ("state", "spool", "log"):
            (root / sub).mkdir(parents=True, exist_ok=True)
        key = root / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        subprocess.run([_program("munged"), "--force", f"--key-file={key}", f"--socket={root / 'munge.sock'}",
                        f"--pid-file={root / 'munged.pid'}", f"--log-file={root / 'log' / 'munged.log'}",
                        f"--seed-file={root / 'munged.seed'}"], check=True)
        user = subprocess.run(["id", "-un"], capture_output=True, text=True, check=True).stdout.strip()
        host = socket.gethostname()
        conf = f"""ClusterName=dustaggtest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
AuthType=auth/munge
AuthInfo=socket={root / 'munge.sock'}
CredType=cred/munge
SlurmUser={user}
SlurmdUser={user}
StateSaveLocation={root / 'state'}
SlurmdSpoolDir={root / 'spool'}
SlurmctldPidFile={root / 'slurmctld.pid'}
SlurmdPidFile={root / 'slurmd.pid'}
SlurmctldLogFile={root / 'log' / 'slurmctld.log'}
SlurmdLogFile={root / 'log' / 'slurmd.log'}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
MinJobAge=2
NodeName={host} NodeAddr=127.0.0.1 CPUs={self.cpus} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""
        (root / "slurm.conf").write_text(conf)
        subprocess.run([_program("slurmctld"), "-i"], env=self.env, check=True)
        subprocess.run([_program("slurmd")], env=self.env, check=True)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            info = subprocess.run(["sinfo", "--noheader", "--format=%T"], env=self.env, capture_output=True, text=True)
            if info.returncode == 0 and info.stdout.strip() == "idle":
                return
            time.sleep(0.2)
        raise RuntimeError(f"the local Slurm did not come up in {timeout_s} s; logs in {root / 'log'}")

    def stop(self) -> None:
        subprocess.run(["scontrol", "shutdown"], env=self.env, capture_output=True)
        for name in ("slurmd.pid", "slurmctld.pid", "munged.pid"):
            pid_file = self.root / name
            deadline = time.monotonic() + 10.0
            while pid_file.exists() and time.monotonic() < deadline:
                try:
                    pid = int(pid_file.read_text().split()[0])
                    os.kill(pid, signal.SIGTERM if time.monotonic() + 5.0 < deadline else signal.SIGKILL)
                except (ValueError, IndexError, ProcessLookupError):
                    break
                except PermissionError:
                    break
                time.sleep(0.2)

    def run(self, *args, check=True) -> subprocess.CompletedProcess:
        return subprocess.run([*map(str, args)], env=self.env, capture_output=True, text=True, check=check)

    def wait_for_jobs(self, job_ids, timeout_s: float = 120.0) -> None:
        """Until squeue lists none of the jobs."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            q = self.run("squeue", "--noheader", "--array", "--format=%i %T", "--jobs=" + ",".join(job_ids), check=False)
            if q.returncode != 0 or not q.stdout.strip():
                return
            time.sleep(0.3)
        raise TimeoutError(f"Slurm jobs {job_ids} still queued after {timeout_s} s")
