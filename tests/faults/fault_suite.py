#!/usr/bin/env python3
"""Fault suite: every recorded step is stored exactly once through crashes and link faults.

Usage: fault_suite.py BUILD_DIR [--seed N ...] [--kind KIND ...] [--keep] [--list]
                                [--corrupt] [--trial-timeout-s S]

Drives the real binaries of BUILD_DIR (server/drc-server, arm_agent/drc-arm,
policy_service/drc-policy, operator_console/drc-console) on 127.0.0.1 only, Python 3 standard
library only. Each trial is one kind of fault at seeded random points (the seed fixes every random
choice of the trial: clocks, when to kill, how long to stay down, delays), in a temporary
directory of its own (removed afterwards unless --keep):

  server_kill     kill -9 of drc-server while two arms (harvest, wipe) record; restarted on the
                  same --db and port after a random pause (once or twice per trial)
  arm_kill        kill -9 of one drc-arm mid-run; restarted on the same --spool and --arm-id
  trainer_kill    kill -9 of drc-policy during a training job while an arm records; the job must
                  end FAILED (not stay running), a job queued after the restart must succeed
  console_kill    kill -9 of `drc-console operate --input sim-expert --clock lockstep` (which
                  commands and answers the arms' episodes); restarted to run more episodes
  link_delay      every byte between the arms and the server delayed (a TCP proxy of this test)
  link_blackhole  for 5 s the proxy accepts bytes both ways and forwards none (dropped)
  link_reset      the proxy resets (RST) every arm connection, at random times
  arm_exit_under_load
                  no fault: 16 drc-arm --episodes 1 exits while the disk is busy with fsyncs
                  (the regression check for the recorder's exit race fixed in 8202a51)

Each process that is killed is restarted on the same files, and the run goes on until the arms'
episodes are uploaded (every drc-arm --episodes N exits 0: all its steps acknowledged). Then
drc-server is stopped with SIGTERM (it must exit 0) and its database checked with SQL:

  * every episode an arm logged as ended ("episode ID ended: OUTCOME (..., N steps") holds
    exactly steps 0..N-1, once each, is ended, with that outcome and reported_step_count N;
  * an arm killed mid-run: every step its spool still held at the kill (copied right after the
    kill) is stored; its open episode is ended (the restarted arm closes it as aborted);
  * every episode in the database is ended and its step indices run 0..n-1 without a gap or a
    duplicate; no episode an arm never reported;
  * PRAGMA integrity_check is ok (server database and every spool); every spool is empty (no
    step pending, none quarantined) at the end.

Each trial prints one line with its seed; `--seed N` runs that trial alone (add `--keep` to look
at its logs and databases). At the end: faults injected by kind, steps recorded / acknowledged /
stored, lost, duplicated, integrity, the time taken. Exits 1 on any violation, 2 on a missing
build. The checks themselves are tested on each run: a copy of the first trial's database is
damaged four ways (a step deleted mid-episode, an episode's last step deleted, an episode
un-ended, a step stored twice) and each damage must be reported. --corrupt deletes a step from
every trial's real database before its check (the suite must then fail).
"""

import argparse
import asyncio
import collections
import ctypes
import hashlib
import os
import random
import re
import shutil
import signal
import socket
import sqlite3
import struct
import subprocess
import sys
import tempfile
import threading
import time

# (kind, seeds): every seed is one trial, and seeds are unique across kinds, so `--seed N` alone
# names a trial.
TRIALS = [
    ("server_kill", range(1, 8)),
    ("arm_kill", range(8, 15)),
    ("trainer_kill", range(15, 18)),
    ("console_kill", range(18, 21)),
    ("link_delay", range(21, 23)),
    ("link_blackhole", range(23, 25)),
    ("link_reset", range(25, 27)),
    ("arm_exit_under_load", range(27, 28)),
]
KINDS = [kind for kind, _ in TRIALS]
BLACKHOLE_S = 5.0

TOKENS = {
    "admin": "fault-admin-token",
    "arm": "fault-arm-token",
    "operator": "fault-operator-token",
    "viewer": "fault-viewer-token",
    "trainer": "fault-trainer-token",
}
SERVER_TO_TRAINER = "fault-server-to-trainer"

ENDED = re.compile(r"episode (\S+) ended: (\S+) \(score [^,]*, (\d+) steps")
STARTED = re.compile(r"episode (\S+) started")
UPLOADED = re.compile(r"(\d+) episodes, (\d+) steps, all uploaded")

_PR_SET_PDEATHSIG = 1
_libc = ctypes.CDLL(None, use_errno=True)


def _die_with_parent():
    # A child outlives nothing: killed when this script dies, even by SIGKILL (ctest's timeout).
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


class TrialError(Exception):
    """The run could not go on (a process did not start, exit or finish in time)."""


def tail(path, lines=25):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return ""


def read(path):
    try:
        with open(path, errors="replace") as f:
            return f.read()
    except OSError:
        return ""


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout_s, what, period_s=0.05):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(period_s)
    raise TrialError("timed out after %.0f s waiting for %s" % (timeout_s, what))


class Child:
    """One started binary; output to files in the trial's directory."""

    everyone = []

    def __init__(self, name, argv, log, env, out=None):
        self.name, self.argv, self.log, self.out = name, argv, log, out
        self.killed = False
        with open(log, "wb") as err:
            stdout = open(out, "wb") if out else err
            try:
                self.process = subprocess.Popen(argv, stdout=stdout, stderr=err,
                                                stdin=subprocess.DEVNULL, env=env,
                                                preexec_fn=_die_with_parent)
            finally:
                if out:
                    stdout.close()
        Child.everyone.append(self)

    def alive(self):
        return self.process.poll() is None

    def kill9(self):
        """kill -9; returns the exit status (-9)."""
        self.killed = True
        if self.alive():
            os.kill(self.process.pid, signal.SIGKILL)
        return self.process.wait()

    def stop(self, grace_s=15.0):
        """SIGTERM, SIGKILL after grace_s; returns the exit status."""
        if self.alive():
            self.process.send_signal(signal.SIGTERM)
            try:
                return self.process.wait(grace_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
        return self.process.wait()

    def wait(self, timeout_s):
        try:
            return self.process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            raise TrialError("%s did not exit within %.0f s:\n%s" %
                             (self.name, timeout_s, tail(self.log, 15)))

    @staticmethod
    def kill_everyone():
        for child in Child.everyone:
            if child.alive():
                try:
                    child.process.kill()
                    child.process.wait(10)
                except (OSError, subprocess.TimeoutExpired):
                    pass
        Child.everyone = []


# ------------------------------------------------------------------------------------------------
# The link: a TCP proxy between the arms and the server.

class Proxy:
    """127.0.0.1:port -> 127.0.0.1:upstream, with added delay, a blackhole and resets."""

    def __init__(self, upstream_port, delay_s=0.0):
        self.upstream_port = upstream_port
        self.delay_s = delay_s
        self.blackhole_until = 0.0
        self.dropped_bytes = 0
        self.forwarded_bytes = 0
        self.connections = 0
        self.resets = 0
        self._conns = set()
        self._loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        if not self._ready.wait(10) or not self.port:
            raise TrialError("the proxy did not start")

    def _run(self):
        asyncio.set_event_loop(self._loop)
        self.port = 0
        try:
            self._server = self._loop.run_until_complete(
                asyncio.start_server(self._client, "127.0.0.1", 0))
            self.port = self._server.sockets[0].getsockname()[1]
        finally:
            self._ready.set()
        self._loop.run_forever()

    def blackholed(self):
        return time.monotonic() < self.blackhole_until

    def blackhole(self, seconds):
        self.blackhole_until = time.monotonic() + seconds

    def reset_all(self):
        """Every open connection reset (RST both ways); returns how many."""
        done = threading.Event()
        count = [0]

        def reset():
            for conn in list(self._conns):
                for writer in conn:
                    sock = writer.get_extra_info("socket")
                    try:
                        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER,
                                        struct.pack("ii", 1, 0))
                    except OSError:
                        pass
                    writer.transport.abort()
                count[0] += 1
            done.set()

        self._loop.call_soon_threadsafe(reset)
        done.wait(5)
        self.resets += count[0]
        return count[0]

    async def _client(self, down_reader, down_writer):
        self.connections += 1
        try:
            up_reader, up_writer = await asyncio.open_connection("127.0.0.1", self.upstream_port)
        except OSError:
            down_writer.transport.abort()
            return
        conn = (down_writer, up_writer)
        self._conns.add(conn)
        try:
            pumps = [asyncio.ensure_future(self._pump(down_reader, up_writer)),
                     asyncio.ensure_future(self._pump(up_reader, down_writer))]
            await asyncio.wait(pumps, return_when=asyncio.FIRST_COMPLETED)
            for pump in pumps:
                pump.cancel()
        finally:
            self._conns.discard(conn)
            for writer in conn:
                writer.transport.abort()

    async def _pump(self, reader, writer):
        queue = asyncio.Queue()
        loop = asyncio.get_event_loop()

        async def send():
            while True:
                due, data = await queue.get()
                if data is None:
                    return
                wait = due - loop.time()
                if wait > 0:
                    await asyncio.sleep(wait)
                writer.write(data)
                await writer.drain()
                self.forwarded_bytes += len(data)

        sender = asyncio.ensure_future(send())
        try:
            while True:
                data = await reader.read(65536)
                if not data:
                    break
                if self.blackholed():
                    self.dropped_bytes += len(data)  # accepted, never forwarded
                    continue
                queue.put_nowait((loop.time() + self.delay_s, data))
            queue.put_nowait((0.0, None))
            await sender
        except (OSError, asyncio.CancelledError):
            pass
        finally:
            sender.cancel()

    def close(self):
        def stop():
            self._server.close()
            for conn in list(self._conns):
                for writer in conn:
                    writer.transport.abort()
            self._loop.stop()

        if self._loop.is_running():
            self._loop.call_soon_threadsafe(stop)
        self._thread.join(5)


# ------------------------------------------------------------------------------------------------
# Reading databases.

def connect(path):
    # Read-only: never a writer beside the binaries (WAL readers see what is committed).
    return sqlite3.connect("file:%s?mode=ro" % path, uri=True, timeout=5)


def copy_database(path, to):
    """Copies a SQLite file and its -wal (not -shm) as they are, e.g. right after a kill -9."""
    for suffix in ("", "-wal", "-journal"):
        if os.path.exists(path + suffix):
            shutil.copyfile(path + suffix, to + suffix)
    return to


def spool_contents(path):
    """(steps {episode: set(index)}, pending items, quarantined, integrity) of a spool."""
    db = sqlite3.connect(path, timeout=5)
    try:
        steps = collections.defaultdict(set)
        for episode, index in db.execute(
                "SELECT episode_id, step_index FROM pending WHERE kind = 0"):
            steps[episode].add(index)
        items = db.execute("SELECT COUNT(*) FROM pending").fetchone()[0]
        quarantined = db.execute("SELECT COUNT(*) FROM quarantine").fetchone()[0]
        integrity = [r[0] for r in db.execute("PRAGMA integrity_check")]
        return steps, items, quarantined, integrity
    finally:
        db.close()


def spool_pending(path):
    """Pending items of a live spool (read-only), or None while it cannot be read."""
    if not os.path.exists(path):
        return None
    try:
        db = connect(path)
        try:
            return db.execute("SELECT COUNT(*) FROM pending").fetchone()[0]
        finally:
            db.close()
    except sqlite3.Error:
        return None


# ------------------------------------------------------------------------------------------------
# One trial.

class ArmRun:
    """One drc-arm process (an arm restarted after a kill is a new run on the same spool)."""

    def __init__(self, arm_id, task, spool, child, episodes):
        self.arm_id, self.task, self.spool, self.child = arm_id, task, spool, child
        self.episodes = episodes
        self.snapshot = None  # spool copy taken right after a kill -9: {episode: set(index)}

    @property
    def killed(self):
        return self.child.killed

    def log(self):
        return read(self.child.log)

    def ended(self):
        return {m.group(1): (m.group(2), int(m.group(3))) for m in ENDED.finditer(self.log())}

    def started(self):
        return [m.group(1) for m in STARTED.finditer(self.log())]


class Trial:
    def __init__(self, kind, seed, build, root, env, args):
        self.kind, self.seed, self.build, self.env, self.args = kind, seed, build, env, args
        self.rng = random.Random("%s/%d" % (kind, seed))
        self.dir = os.path.join(root, "%s-%d" % (kind, seed))
        os.makedirs(self.dir)
        self.db = os.path.join(self.dir, "drc.db")
        self.tokens = os.path.join(self.dir, "tokens")
        with open(self.tokens, "w") as f:
            for role, token in TOKENS.items():
                f.write("%s %s%s\n" % (role, token, " faults" if role == "operator" else ""))
        self.server = None
        self.server_port = 0
        self.server_starts = 0
        self.server_extra = []
        self.arm_runs = []
        self.faults = collections.Counter()
        self.notes = []
        self.violations = []
        self.figures = collections.Counter()
        self.children = []
        self.proxy = None
        self.started = time.monotonic()

    def binary(self, folder, name):
        return os.path.join(self.build, folder, name)

    def path(self, name):
        return os.path.join(self.dir, name)

    def start(self, name, argv, out=False):
        count = sum(1 for c in self.children if c.name == name) + 1
        stem = self.path("%s-%d" % (name, count))
        child = Child(name, argv, stem + ".log", self.env, stem + ".out" if out else None)
        self.children.append(child)
        return child

    def deadline_left(self):
        return self.args.trial_timeout_s - (time.monotonic() - self.started)

    # -- server
    def start_server(self):
        port = self.server_port  # 0 the first time; the same port after a restart
        self.server_starts += 1
        argv = [self.binary("server", "drc-server"), "--listen", "127.0.0.1:%d" % port,
                "--db", self.db, "--tokens", self.tokens, "--retrain-every", "0"]
        self.server = self.start("server", argv + self.server_extra, out=True)

        def listening():
            if not self.server.alive():
                raise TrialError("drc-server exited %s:\n%s" %
                                 (self.server.process.returncode, tail(self.server.log)))
            m = re.search(r"listening on 127\.0\.0\.1:(\d+)", read(self.server.out))
            return int(m.group(1)) if m else 0

        self.server_port = wait_for(listening, 20, "drc-server's 'listening on' line")
        return self.server_port

    def kill_server(self):
        rc = self.server.kill9()
        self.faults["server_kill"] += 1
        return rc

    # -- arms
    def start_arm(self, arm_id, task, episodes, address, clock="lockstep", first_seed=1,
                  extra=()):
        spool = self.path("%s.spool" % arm_id)
        argv = [self.binary("arm_agent", "drc-arm"), "--server", address, "--arm-id", arm_id,
                "--token", TOKENS["arm"], "--backend", "sim", "--task", task,
                "--episodes", str(episodes), "--spool", spool, "--seed", str(first_seed),
                "--telemetry-frames-hz", "0"]
        if clock == "lockstep":
            argv += ["--clock", "lockstep"]
        else:
            argv += ["--clock", "wall", "--time-scale", str(clock)]
        run = ArmRun(arm_id, task, spool, self.start("arm-" + arm_id, argv + list(extra)),
                     episodes)
        self.arm_runs.append(run)
        return run

    def kill_arm(self, run):
        run.child.kill9()
        self.faults["arm_kill"] += 1
        snapshot = copy_database(run.spool, self.path("%s-killed-%d.spool" %
                                                      (run.arm_id, len(self.arm_runs))))
        run.snapshot = spool_contents(snapshot)[0]

    def wait_arms(self, runs, timeout_s=None):
        """Each arm exits 0 only when it ran its episodes and every step was acknowledged."""
        for run in runs:
            limit = max(5.0, self.deadline_left()) if timeout_s is None else timeout_s
            rc = run.child.wait(limit)
            if rc != 0:
                self.violations.append("%s exited %d (3: not all uploaded):\n%s" %
                                       (run.arm_id, rc, tail(run.child.log, 12)))

    def wait_started(self, run, timeout_s=30):
        def started():
            if not run.child.alive():
                raise TrialError("%s exited %s before its first episode:\n%s" %
                                 (run.arm_id, run.child.process.returncode,
                                  tail(run.child.log)))
            return bool(run.started())

        wait_for(started, timeout_s, "%s's first episode" % run.arm_id)

    def wait_drained(self, run, timeout_s=30):
        """An arm waiting for commands (--episodes 0): its spool empty, no episode open."""
        def drained():
            ended = run.ended()
            return (all(e in ended for e in run.started()) and
                    spool_pending(run.spool) == 0)

        wait_for(drained, timeout_s, "%s to upload everything" % run.arm_id, 0.1)

    def stop_server(self):
        rc = self.server.stop()
        if rc != 0:
            self.violations.append("drc-server exited %d on SIGTERM:\n%s" %
                                   (rc, tail(self.server.log, 12)))

    def close(self):
        if self.proxy:
            self.proxy.close()
        for child in self.children:
            if child.alive():
                child.process.kill()
                child.process.wait()

    def pause(self, low, high):
        seconds = self.rng.uniform(low, high)
        time.sleep(seconds)
        return seconds


# ------------------------------------------------------------------------------------------------
# The trials. Each leaves every arm exited (or stopped after uploading) and the server running.

def two_arms(trial, address, clock, harvest_episodes=3, wipe_episodes=2):
    return [trial.start_arm("h1", "harvest", harvest_episodes, address, clock),
            trial.start_arm("w1", "wipe", wipe_episodes, address, clock)]


def pick_clock(trial):
    # lockstep: as fast as the machine allows; 10: the wall clock, simulated time 10x faster.
    return trial.rng.choice(["lockstep", "lockstep", 10])


def run_server_kill(trial):
    clock = pick_clock(trial)
    address = "127.0.0.1:%d" % trial.start_server()
    arms = two_arms(trial, address, clock)
    trial.wait_started(arms[0])
    kills = trial.rng.choice([1, 1, 2])
    for i in range(kills):
        after = trial.pause(0.1, 2.0 if clock == "lockstep" else 3.0)
        trial.kill_server()
        down = trial.pause(0.0, 1.0)
        trial.start_server()
        trial.notes.append("kill %.2f s in, down %.2f s" % (after, down))
    trial.notes.insert(0, "clock %s" % clock)
    trial.wait_arms(arms)


def run_arm_kill(trial):
    clock = pick_clock(trial)
    address = "127.0.0.1:%d" % trial.start_server()
    arms = two_arms(trial, address, clock)
    victim = trial.rng.choice(arms)
    # On the wall clock the arm may also be killed while the server is down, its spool holding
    # every step since (lockstep arms do not step without the server).
    offline = clock != "lockstep" and trial.rng.random() < 0.6
    trial.wait_started(victim)
    after = trial.pause(0.05, 1.5 if clock == "lockstep" else 2.0)
    if offline:
        trial.kill_server()
        trial.pause(0.3, 1.2)
    trial.kill_arm(victim)
    down = trial.pause(0.0, 0.5)
    if offline:
        trial.start_server()
    finished = len(victim.ended())
    remaining = max(1, victim.episodes - finished)
    again = trial.start_arm(victim.arm_id, victim.task, remaining, address, clock,
                            first_seed=finished + 1)
    trial.notes.append("clock %s, %s killed %.2f s into its episodes%s (%d ended), down %.2f s,"
                       " %d spooled steps at the kill" %
                       (clock, victim.arm_id, after, " with the server down" if offline else "",
                        finished, down,
                        sum(len(s) for s in victim.snapshot.values())))
    trial.wait_arms([a for a in arms if a is not victim] + [again])


def jobs(trial):
    db = connect(trial.db)
    try:
        return db.execute("SELECT job_id, state, error, result_policy_version FROM "
                          "training_jobs ORDER BY created_ns").fetchall()
    except sqlite3.Error:
        return []
    finally:
        db.close()


def console(trial, *args):
    return [trial.binary("operator_console", "drc-console"), "--server",
            "127.0.0.1:%d" % trial.server_port, "--token", TOKENS["operator"]] + list(args)


def run_trainer_kill(trial):
    trainer_port = free_port()
    trial.server_extra = ["--trainer", "127.0.0.1:%d" % trainer_port,
                          "--trainer-token", SERVER_TO_TRAINER]
    address = "127.0.0.1:%d" % trial.start_server()
    trainer_argv = [trial.binary("policy_service", "drc-policy"), "--listen",
                    "127.0.0.1:%d" % trainer_port, "--server", address, "--token",
                    TOKENS["trainer"], "--accept-token", SERVER_TO_TRAINER]
    trainer = trial.start("policy", trainer_argv, out=True)
    # Demonstrations to train on.
    demos = trial.start_arm("h1", "harvest", 1, address, "lockstep",
                            extra=["--dataset-tag", "demo"])
    trial.wait_arms([demos])
    wait_for(lambda: "listening on" in read(trainer.out), 20, "drc-policy to listen")
    # A job long enough to be killed in (it would run ~10 s), and an arm recording meanwhile.
    queue = trial.start("train", console(trial, "train", "--task", "harvest", "--base", "none",
                                         "--model", "mlp", "--epochs", "5000", "--json"))
    if queue.wait(30) != 0:
        raise TrialError("drc-console train failed:\n" + tail(queue.log))
    recorder = trial.start_arm("w1", "wipe", 2, address, pick_clock(trial))
    wait_for(lambda: "training mlp" in read(trainer.log), 30, "the training to start")
    after = trial.pause(0.05, 2.0)
    trainer.kill9()
    trial.faults["trainer_kill"] += 1
    killed_job = wait_for(lambda: [j for j in jobs(trial) if j[1] in (3, 4, 5)], 20,
                          "the killed job to finish")[0]
    if killed_job[1] != 4:
        trial.violations.append("the job running when drc-policy was killed ended in state %d, "
                                "not FAILED: %r" % (killed_job[1], killed_job))
    down = trial.pause(0.0, 1.0)
    trainer = trial.start("policy", trainer_argv, out=True)
    wait_for(lambda: "listening on" in read(trainer.out), 20, "drc-policy to listen again")
    again = trial.start("train", console(trial, "train", "--task", "harvest", "--base", "none",
                                         "--model", "mlp", "--epochs", "100", "--wait",
                                         "--timeout-s", "60", "--json"))
    rc = again.wait(max(10.0, trial.deadline_left()))
    all_jobs = jobs(trial)
    if rc != 0 or len(all_jobs) != 2 or all_jobs[1][1] != 3:
        trial.violations.append("the job queued after drc-policy's restart did not succeed "
                                "(console %d): %r\n%s" % (rc, all_jobs, tail(again.log, 8)))
    trial.notes.append("killed %.2f s into training (%s: %s), down %.2f s" %
                       (after, killed_job[0], killed_job[2][:60], down))
    trial.wait_arms([recorder])
    trainer.stop()


def run_console_kill(trial):
    address = "127.0.0.1:%d" % trial.start_server()
    arms = two_arms(trial, address, "lockstep", 0, 0)  # episodes come from the console
    for run in arms:
        wait_for(lambda: "connected to" in run.log(), 30, "%s to connect" % run.arm_id)
    operate = ["operate", "--input", "sim-expert", "--arm", "h1", "--arm", "w1", "--clock",
               "lockstep", "--method", "drc", "--plain", "--label", "faults"]
    episodes = 3
    first = trial.start("console", console(trial, *operate, "--episodes", str(episodes)))
    wait_for(lambda: any(run.started() for run in arms) or not first.alive(), 30,
             "the console's first episode")
    after = trial.pause(0.05, 1.5)
    was_running = first.alive()
    first.kill9()
    trial.faults["console_kill"] += 1
    down = trial.pause(0.0, 0.5)
    second = trial.start("console", console(trial, *operate, "--episodes", "1", "--seed", "11"))
    rc = second.wait(max(10.0, trial.deadline_left()))
    if rc != 0:
        trial.violations.append("the restarted drc-console exited %d:\n%s" %
                                (rc, tail(second.log, 10)))
    for run in arms:
        trial.wait_drained(run)
        rc = run.child.stop()
        if rc != 0:
            trial.violations.append("%s exited %d on SIGTERM" % (run.arm_id, rc))
    trial.notes.append("console killed %.2f s into its episodes%s, down %.2f s; %d episodes" %
                       (after, "" if was_running else " (it had already finished)", down,
                        sum(len(run.ended()) for run in arms)))


def run_link(trial):
    port = trial.start_server()
    delay = trial.rng.uniform(0.01, 0.06) if trial.kind == "link_delay" else 0.0
    trial.proxy = Proxy(port, delay)
    address = "127.0.0.1:%d" % trial.proxy.port
    clock = 10
    arms = two_arms(trial, address, clock, 2, 2)
    trial.wait_started(arms[0])
    if trial.kind == "link_delay":
        trial.faults["link_delay"] += 1
        trial.notes.append("clock %s, %.0f ms each way on every byte" % (clock, delay * 1e3))
    elif trial.kind == "link_blackhole":
        after = trial.pause(0.2, 1.5)
        trial.proxy.blackhole(BLACKHOLE_S)
        trial.faults["link_blackhole"] += 1
        time.sleep(BLACKHOLE_S)
        trial.notes.append("clock %s, %g s blackhole %.2f s in, %d bytes dropped" %
                           (clock, BLACKHOLE_S, after, trial.proxy.dropped_bytes))
    else:
        times = []
        for _ in range(trial.rng.choice([1, 2, 3])):
            times.append(trial.pause(0.2, 1.2))
            trial.proxy.reset_all()
            trial.faults["link_reset"] += 1
        trial.notes.append("clock %s, resets after %s s (%d connections reset)" %
                           (clock, ", ".join("%.2f" % t for t in times), trial.proxy.resets))
    trial.wait_arms(arms)
    trial.notes.append("%d proxy connections" % trial.proxy.connections)


def run_arm_exit_under_load(trial):
    """The regression check for drc-arm's exit race, fixed in 8202a51: its recorder thread could
    leave its loop at Finish() without spooling what the control loop emitted after its last Pop,
    so an arm exited 0 ("all uploaded") having lost its last step and the end of its last episode
    (arm_agent/recorder.cc). No fault is injected: 16 drc-arm --episodes 1 exits while two threads
    write and fsync (slow spool transactions widen the window). Before the fix this trial
    reproduced the race in 1 of 5 runs."""
    address = "127.0.0.1:%d" % trial.start_server()
    stop = threading.Event()

    def fsync_load(path):
        with open(path, "wb") as f:
            while not stop.is_set():
                f.write(os.urandom(1 << 20))
                f.flush()
                os.fsync(f.fileno())
                f.seek(0)

    loaders = [threading.Thread(target=fsync_load, args=(trial.path("load-%d" % i),), daemon=True)
               for i in range(2)]
    for loader in loaders:
        loader.start()
    try:
        for i in range(0, 16, 2):
            runs = [trial.start_arm("x%02d" % j, "wipe", 1, address, "lockstep")
                    for j in (i, i + 1)]
            trial.wait_arms(runs)
    finally:
        stop.set()
        for loader in loaders:
            loader.join(10)
    trial.notes.append("16 arm exits under fsync load")


RUNNERS = {
    "server_kill": run_server_kill,
    "arm_kill": run_arm_kill,
    "trainer_kill": run_trainer_kill,
    "console_kill": run_console_kill,
    "link_delay": run_link,
    "link_blackhole": run_link,
    "link_reset": run_link,
    "arm_exit_under_load": run_arm_exit_under_load,
}


# ------------------------------------------------------------------------------------------------
# The checks.

def check_database(db_path, arm_runs):
    """(violations, figures) of one trial's stored steps against what its arms recorded."""
    violations = []
    figures = collections.Counter()
    db = connect(db_path)
    try:
        integrity = [r[0] for r in db.execute("PRAGMA integrity_check")]
        episodes = {row[0]: row[1:] for row in db.execute(
            "SELECT episode_id, arm_id, ended, outcome, reported_step_count FROM episodes")}
        shape = {row[0]: row[1:] for row in db.execute(
            "SELECT episode_id, COUNT(*), COUNT(DISTINCT step_index), MIN(step_index), "
            "MAX(step_index) FROM steps GROUP BY episode_id")}
        present = collections.defaultdict(set)
        for episode, index in db.execute("SELECT episode_id, step_index FROM steps"):
            present[episode].add(index)
        figures["stored"] = db.execute("SELECT COUNT(*) FROM steps").fetchone()[0]
    finally:
        db.close()
    if integrity != ["ok"]:
        violations.append("PRAGMA integrity_check: %s" % "; ".join(integrity[:5]))
        figures["integrity_failures"] += 1

    def flag(episode, message, figure=None, amount=0):
        violations.append("%s: %s" % (episode, message))
        if figure:
            figures[figure] += amount

    expected = {}  # episode -> steps the arms recorded (0..n-1)
    known = set()
    killed_arms = set()
    for run in arm_runs:
        ended = run.ended()
        known.update(run.started())
        known.update(ended)
        if run.killed:
            killed_arms.add(run.arm_id)
            for episode, indices in run.snapshot.items():
                known.add(episode)
                missing = indices - present.get(episode, set())
                if missing:
                    flag(episode, "%d step(s) the spool held when %s was killed are not stored "
                         "(first %d)" % (len(missing), run.arm_id, min(missing)),
                         "lost", len(missing))
                expected[episode] = max(expected.get(episode, 0), max(indices) + 1)
            for episode in run.started():
                # Steps acknowledged before the kill left the spool: they count as recorded
                # (their indices must still run 0..n-1 without a gap, checked below).
                count = shape.get(episode, (0,))[0]
                if count:
                    expected[episode] = max(expected.get(episode, 0), count)
            for episode, (outcome, steps) in ended.items():
                row = episodes.get(episode)
                if row and row[2] == outcome:  # the end reached the spool before the kill
                    expected[episode] = steps
            continue
        for episode in run.started():
            if episode not in ended:
                flag(episode, "%s started it but never ended it" % run.arm_id)
        for episode, (outcome, steps) in ended.items():
            expected[episode] = steps
            row = episodes.get(episode)
            if row is None:
                flag(episode, "%s recorded it (%d steps) but it is not stored" %
                     (run.arm_id, steps))
                continue
            if row[2] != outcome or row[3] != steps:
                flag(episode, "stored outcome %r, %d steps reported; %s logged %r, %d" %
                     (row[2], row[3], run.arm_id, outcome, steps))

    for episode, steps in expected.items():
        missing = set(range(steps)) - present.get(episode, set())
        if missing:
            flag(episode, "%d of its %d steps missing (first %d)" %
                 (len(missing), steps, min(missing)), "lost", len(missing))
        figures["recorded"] += steps
    for episode, (arm_id, ended, outcome, reported) in sorted(episodes.items()):
        count, distinct, low, high = shape.get(episode, (0, 0, None, None))
        if not ended:
            flag(episode, "not ended (%d steps stored)" % count, "not_ended", 1)
        if count != distinct:
            flag(episode, "%d step rows, %d distinct indices" % (count, distinct),
                 "duplicated", count - distinct)
        if count and (low != 0 or high != count - 1):
            flag(episode, "step indices %d..%d, %d stored: a gap" % (low, high, count))
        if episode in expected and count > expected[episode]:
            # The same step stored under a second index, or steps the arm never recorded.
            flag(episode, "%d steps stored, the arm recorded %d" % (count, expected[episode]),
                 "duplicated", count - expected[episode])
        if episode not in known and arm_id not in killed_arms:
            flag(episode, "stored (arm %s, %d steps) but no arm reported it" % (arm_id, count))
    figures["episodes"] = len(episodes)
    return violations, figures


def check_spools(arm_runs):
    violations = []
    for spool in sorted({run.spool for run in arm_runs}):
        _, items, quarantined, integrity = spool_contents(spool)
        name = os.path.basename(spool)
        if items:
            violations.append("%s: %d item(s) still pending (not acknowledged)" % (name, items))
        if quarantined:
            violations.append("%s: %d step(s) quarantined (rejected by the server)" %
                              (name, quarantined))
        if integrity != ["ok"]:
            violations.append("%s: integrity_check %s" % (name, "; ".join(integrity[:3])))
    return violations


def check_policies(db_path):
    """A stored policy's artifact matches its checksum; a failed job stored none."""
    violations = []
    db = connect(db_path)
    try:
        for version, job, sha, size, artifact in db.execute(
                "SELECT version, training_job_id, sha256_hex, size_bytes, artifact FROM policies"):
            if hashlib.sha256(artifact).hexdigest() != sha or len(artifact) != size:
                violations.append("policy %s (job %s): artifact does not match its sha256/size" %
                                  (version, job))
        for (job,) in db.execute(
                "SELECT p.training_job_id FROM policies p JOIN training_jobs j "
                "ON j.job_id = p.training_job_id WHERE j.state != 3"):
            violations.append("job %s did not succeed but stored a policy" % job)
    finally:
        db.close()
    return violations


def corrupt(db_path):
    """--corrupt: deletes one step from the middle of the longest episode."""
    db = sqlite3.connect(db_path)
    try:
        row = db.execute("SELECT episode_id, COUNT(*) FROM steps GROUP BY episode_id "
                         "ORDER BY 2 DESC LIMIT 1").fetchone()
        if row:
            db.execute("DELETE FROM steps WHERE episode_id = ? AND step_index = ?",
                       (row[0], row[1] // 2))
            db.commit()
            return "deleted step %d of %s" % (row[1] // 2, row[0])
    finally:
        db.close()
    return "nothing to delete"


def step_copy_sql(db_path):
    """INSERT ... SELECT that stores the last step of the longest episode again under the next
    index, every column copied (read from the schema, so a new step column needs no edit here)."""
    db = sqlite3.connect(db_path)
    try:
        columns = [row[1] for row in db.execute("PRAGMA table_info(steps)")]
    finally:
        db.close()
    values = ["step_index + 1" if c == "step_index" else c for c in columns]
    return ("INSERT INTO steps (%s) SELECT %s FROM steps WHERE (episode_id, step_index) = "
            "(SELECT episode_id, MAX(step_index) FROM steps GROUP BY episode_id ORDER BY 2 DESC "
            "LIMIT 1)" % (", ".join(columns), ", ".join(values)))


def self_test(trial, scratch):
    """The checks catch damage: a copy of a passing trial's database, damaged three ways."""
    damages = [
        ("a step deleted mid-episode",
         "DELETE FROM steps WHERE episode_id = (SELECT episode_id FROM episodes "
         "ORDER BY reported_step_count DESC LIMIT 1) AND step_index = 5"),
        ("an episode's last step deleted",
         "DELETE FROM steps WHERE episode_id = (SELECT episode_id FROM episodes "
         "ORDER BY reported_step_count DESC LIMIT 1) AND step_index = (SELECT MAX(step_index) "
         "FROM steps WHERE episode_id = (SELECT episode_id FROM episodes "
         "ORDER BY reported_step_count DESC LIMIT 1))"),
        ("an episode un-ended", "UPDATE episodes SET ended = 0 WHERE rowid = (SELECT MIN(rowid) "
         "FROM episodes)"),
        ("a step stored twice (under the next index)", step_copy_sql(trial.db)),
    ]
    caught = 0
    for i, (what, sql) in enumerate(damages):
        copy = os.path.join(scratch, "selftest-%d.db" % i)
        copy_database(trial.db, copy)
        db = sqlite3.connect(copy)
        db.execute(sql)
        db.commit()
        db.close()
        violations, _ = check_database(copy, trial.arm_runs)
        if violations:
            caught += 1
        else:
            print("  checker self-test: %s NOT caught" % what)
    return caught, len(damages)


# ------------------------------------------------------------------------------------------------

def base_environment():
    env = {k: v for k, v in os.environ.items()
           if k.lower() not in ("http_proxy", "https_proxy", "all_proxy", "grpc_proxy")
           and k not in ("DRC_SERVER", "DRC_TOKEN")}
    env["no_proxy"] = env["NO_PROXY"] = "127.0.0.1,localhost"
    return env


def run_trial(kind, seed, build, root, env, args):
    trial = Trial(kind, seed, build, root, env, args)
    started = time.monotonic()
    try:
        RUNNERS[kind](trial)
        trial.stop_server()
    except TrialError as error:
        trial.violations.append("run: %s" % error)
    finally:
        trial.close()
    if trial.server_starts and os.path.exists(trial.db):
        if args.corrupt:
            trial.notes.append("--corrupt: " + corrupt(trial.db))
        violations, figures = check_database(trial.db, trial.arm_runs)
        trial.violations += violations
        trial.figures.update(figures)
        trial.violations += check_spools(trial.arm_runs)
        if kind == "trainer_kill":
            trial.violations += check_policies(trial.db)
    seconds = time.monotonic() - started
    status = "FAIL" if trial.violations else "ok"
    print("seed %2d %-19s %s  %5.1f s  %d episodes, %d steps stored, lost %d, duplicated %d; %s"
          % (seed, kind, status, seconds, trial.figures["episodes"], trial.figures["stored"],
             trial.figures["lost"], trial.figures["duplicated"], "; ".join(trial.notes)),
          flush=True)
    for violation in trial.violations:
        print("    VIOLATION: " + violation.replace("\n", "\n      | "))
    if trial.violations:
        print("    repeat: python3 %s %s --seed %d --keep" % (sys.argv[0], build, seed))
    return trial


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build", help="the build directory (server/drc-server, ...)")
    parser.add_argument("--seed", type=int, action="append", help="run this trial only "
                        "(repeatable)")
    parser.add_argument("--kind", action="append", choices=KINDS, help="run these kinds only")
    parser.add_argument("--keep", action="store_true", help="keep the trials' directories")
    parser.add_argument("--keep-failed", action="store_true",
                        help="keep the directories of trials with violations")
    parser.add_argument("--list", action="store_true", help="list the trials and exit")
    parser.add_argument("--corrupt", action="store_true",
                        help="delete a step from each trial's database before its check "
                        "(the suite must fail)")
    parser.add_argument("--trial-timeout-s", type=float, default=60,
                        help="a trial's run is cut after this long (a violation)")
    args = parser.parse_args()
    build = os.path.abspath(args.build)

    trials = [(kind, seed) for kind, seeds in TRIALS for seed in seeds
              if (not args.seed or seed in args.seed) and (not args.kind or kind in args.kind)]
    if args.list:
        for kind, seed in trials:
            print("seed %2d %s" % (seed, kind))
        return 0
    if not trials:
        print("no trial matches --seed/--kind (see --list)")
        return 2
    needed = [("server", "drc-server"), ("arm_agent", "drc-arm")]
    kinds = {kind for kind, _ in trials}
    if "trainer_kill" in kinds:
        needed += [("policy_service", "drc-policy"), ("operator_console", "drc-console")]
    if "console_kill" in kinds:
        needed += [("operator_console", "drc-console")]
    for folder, name in needed:
        if not os.access(os.path.join(build, folder, name), os.X_OK):
            print("no %s/%s in %s: build first" % (folder, name, build))
            return 2

    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    root = tempfile.mkdtemp(prefix="drc_faults_")
    env = base_environment()
    began = time.monotonic()
    done = []
    selftest = None
    try:
        for kind, seed in trials:
            trial = run_trial(kind, seed, build, root, env, args)
            done.append(trial)
            if selftest is None and not trial.violations and not args.corrupt:
                selftest = self_test(trial, root)
            if args.keep_failed and trial.violations and not args.keep:
                kept = tempfile.mkdtemp(prefix="drc_faults_failed_%d_" % trial.seed)
                os.rename(trial.dir, os.path.join(kept, os.path.basename(trial.dir)))
                print("    kept in " + kept)
            elif not args.keep:
                shutil.rmtree(trial.dir, ignore_errors=True)
    finally:
        Child.kill_everyone()
        if args.keep:
            print("kept in " + root)
        else:
            shutil.rmtree(root, ignore_errors=True)

    seconds = time.monotonic() - began
    faults = collections.Counter()
    figures = collections.Counter()
    for trial in done:
        faults.update(trial.faults)
        figures.update(trial.figures)
    failed = [t for t in done if t.violations]
    print()
    print("fault suite: %d trial(s), seeds %s" %
          (len(done), ",".join(str(t.seed) for t in done)))
    print("  faults injected: %d (%s)" % (sum(faults.values()), ", ".join(
        "%s %d" % (kind, faults[kind]) for kind in KINDS if faults[kind])))
    print("  episodes stored: %d" % figures["episodes"])
    print("  steps recorded by the arms: %d, acknowledged: %d (every spool empty: %s), "
          "stored: %d" % (figures["recorded"], figures["recorded"] - figures["lost"],
                          "yes" if not any("pending" in v for t in done for v in t.violations)
                          else "NO", figures["stored"]))
    print("  lost: %d, duplicated: %d, episodes not ended: %d" %
          (figures["lost"], figures["duplicated"], figures["not_ended"]))
    print("  integrity: %s" % ("ok" if not figures["integrity_failures"] and not any(
        "integrity_check" in v for t in done for v in t.violations) else "FAILED"))
    if selftest:
        print("  checker self-test: %d/%d damaged databases caught" % selftest)
    print("  time: %.1f s" % seconds)
    if failed:
        print("FAIL: %d trial(s) with violations: seeds %s" %
              (len(failed), ",".join(str(t.seed) for t in failed)))
        return 1
    if selftest and selftest[0] != selftest[1]:
        print("FAIL: the checks missed a damaged database")
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
