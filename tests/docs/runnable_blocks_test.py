#!/usr/bin/env python3
"""The docs are true: every shell block marked runnable in README.md and docs/ runs.

Usage: runnable_blocks_test.py BUILD_DIR [--timeout-s S] [--keep]

A block is runnable when its fence's info string is `sh runnable` (or `bash runnable`):

    ```sh runnable
    drc-server --help
    ```

Each one runs with `bash -euo pipefail` in a fresh temporary directory holding symbolic links to
the repository's top-level folders (so `examples/python/train_bc.py` works as from the
repository root; `build` is BUILD_DIR) and nothing else: its own files land beside them. PATH
has the build tree's drc-* folders first. A block that names a hub variable (below) or runs
drc-console gets a fresh drc-server of its own on 127.0.0.1 (the port it picks, a temporary
database and tokens file), holding one ended episode (a scripted harvest episode of arm `arm-1`,
recorded by drc-arm in lockstep), and these variables:

    DRC_SERVER      the hub's HOST:PORT (drc-console reads it, as --server)
    DRC_TOKEN       an operator token (drc-console reads it, as --token)
    OPERATOR_TOKEN  the same operator token
    VIEWER_TOKEN    a viewer token
    ARM_TOKEN       an arm (fleet) token
    DRC_DB          the hub's SQLite database (what drc-sim-replay reads on the hub's machine)

The hub is stopped afterwards and the directory removed. Nothing leaves 127.0.0.1 (proxy
variables are cleared). Prints one line per block and a summary; exits non-zero when a block
fails, times out, is marked but is not a shell block, or when no marked block is found.
docs/results/ (measured runs, kept as they were) is not read.
"""

import argparse
import glob
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HUB_NAMES = ("DRC_SERVER", "DRC_TOKEN", "OPERATOR_TOKEN", "VIEWER_TOKEN", "ARM_TOKEN", "DRC_DB")
TOKENS = {
    "OPERATOR_TOKEN": "docs-operator-token-0001",
    "VIEWER_TOKEN": "docs-viewer-token-0001",
    "ARM_TOKEN": "docs-arm-token-0001",
}
FENCE = re.compile(r"^( {0,3})(`{3,}|~{3,})(.*)$")


class Block:
    def __init__(self, path, line, info, text):
        self.path, self.line, self.info, self.text = path, line, info, text

    @property
    def where(self):
        return "%s:%d" % (os.path.relpath(self.path, REPO), self.line)

    @property
    def needs_hub(self):
        return "drc-console" in self.text or any(name in self.text for name in HUB_NAMES)


def markdown_files():
    files = [os.path.join(REPO, "README.md")]
    results = os.path.join(REPO, "docs", "results") + os.sep
    for path in sorted(glob.glob(os.path.join(REPO, "docs", "**", "*.md"), recursive=True)):
        if not path.startswith(results):
            files.append(path)
    return files


def marked_blocks(path):
    """Fenced blocks whose info string has the word `runnable` (CommonMark fences)."""
    blocks = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m or (m.group(2)[0] == "`" and "`" in m.group(3)):
            i += 1
            continue
        fence, info, start = m.group(2), m.group(3).strip(), i
        body = []
        i += 1
        while i < len(lines):
            close = FENCE.match(lines[i])
            if (close and close.group(2)[0] == fence[0] and len(close.group(2)) >= len(fence)
                    and not close.group(3).strip()):
                break
            body.append(lines[i])
            i += 1
        i += 1
        if "runnable" in info.split():
            blocks.append(Block(path, start + 1, info, "\n".join(body) + "\n"))
    return blocks


def binary_dirs(build):
    dirs = []
    for pattern in ("*/drc-*", "*/*/drc-*"):
        for binary in sorted(glob.glob(os.path.join(build, pattern))):
            if os.path.isfile(binary) and os.access(binary, os.X_OK):
                folder = os.path.dirname(binary)
                if folder not in dirs:
                    dirs.append(folder)
    return dirs


def base_environment(build):
    env = {k: v for k, v in os.environ.items()
           if k.lower() not in ("http_proxy", "https_proxy", "all_proxy", "grpc_proxy")
           and k not in HUB_NAMES}
    env["no_proxy"] = env["NO_PROXY"] = "127.0.0.1,localhost"
    env["PATH"] = os.pathsep.join(binary_dirs(build) + [env.get("PATH", "/usr/bin:/bin")])
    return env


def stop(process, grace_s=10.0):
    """SIGTERM to the process group, SIGKILL after grace_s."""
    if process.poll() is not None:
        return
    try:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(grace_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    except ProcessLookupError:
        pass


def tail(path, lines=30):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError:
        return ""


class Hub:
    """A drc-server of its own on 127.0.0.1, with one scripted harvest episode stored."""

    def __init__(self, build, directory, env):
        self.dir = directory
        self.db = os.path.join(directory, "drc.db")
        os.makedirs(directory)
        tokens = os.path.join(directory, "tokens")
        with open(tokens, "w") as f:
            f.write("operator %s docs\nviewer %s\narm %s\n" % (
                TOKENS["OPERATOR_TOKEN"], TOKENS["VIEWER_TOKEN"], TOKENS["ARM_TOKEN"]))
        self.log = os.path.join(directory, "server.log")
        self.out = os.path.join(directory, "server.out")
        with open(self.out, "w") as out, open(self.log, "w") as log:
            self.process = subprocess.Popen(
                [os.path.join(build, "server", "drc-server"), "--listen", "127.0.0.1:0",
                 "--db", self.db, "--tokens", tokens, "--retrain-every", "0"],
                stdout=out, stderr=log, stdin=subprocess.DEVNULL, env=env,
                start_new_session=True)
        self.address = None
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and self.process.poll() is None:
            m = re.search(r"listening on (127\.0\.0\.1:\d+)", tail(self.out))
            if m:
                self.address = m.group(1)
                break
            time.sleep(0.05)
        if not self.address:
            raise RuntimeError("drc-server did not start:\n" + tail(self.log))
        arm_log = os.path.join(directory, "arm.log")
        with open(arm_log, "w") as log:
            code = subprocess.call(
                [os.path.join(build, "arm_agent", "drc-arm"), "--server", self.address,
                 "--arm-id", "arm-1", "--token", TOKENS["ARM_TOKEN"], "--backend", "sim",
                 "--task", "harvest", "--clock", "lockstep", "--episodes", "1",
                 "--spool", os.path.join(directory, "arm-1.spool")],
                stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env,
                timeout=60)
        if code != 0:
            raise RuntimeError("drc-arm could not record the hub's episode:\n" + tail(arm_log))

    def variables(self):
        names = dict(TOKENS)
        names.update(DRC_SERVER=self.address, DRC_TOKEN=TOKENS["OPERATOR_TOKEN"], DRC_DB=self.db)
        return names

    def close(self):
        stop(self.process)


def run_block(block, build, env, timeout_s, keep):
    scratch = tempfile.mkdtemp(prefix="drc_docs_block_")
    work = os.path.join(scratch, "work")
    os.makedirs(work)
    for name in sorted(os.listdir(REPO)):
        if not name.startswith(".") and name != "build":
            os.symlink(os.path.join(REPO, name), os.path.join(work, name))
    os.symlink(build, os.path.join(work, "build"))
    script = os.path.join(scratch, "block.sh")
    with open(script, "w") as f:
        f.write(block.text)
    output = os.path.join(scratch, "output.log")
    hub = None
    started = time.monotonic()
    status = "pass"
    try:
        block_env = dict(env, TMPDIR=scratch)
        if block.needs_hub:
            hub = Hub(build, os.path.join(scratch, "hub"), env)
            block_env.update(hub.variables())
        with open(output, "w") as out:
            process = subprocess.Popen(["bash", "-euo", "pipefail", script], cwd=work,
                                       stdout=out, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL, env=block_env,
                                       start_new_session=True)
            try:
                code = process.wait(timeout_s)
                if code != 0:
                    status = "FAIL (exit %d)" % code
            except subprocess.TimeoutExpired:
                status = "FAIL (timed out after %g s)" % timeout_s
            finally:
                # Whatever the block left running in the background goes with it.
                try:
                    os.killpg(process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                process.wait()
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as error:
        status = "FAIL (harness: %s)" % str(error).splitlines()[0]
        with open(output, "a") as out:
            out.write(str(error) + "\n")
    finally:
        if hub:
            hub.close()
    seconds = time.monotonic() - started
    print("%s: %s (%.1f s)" % (block.where, status, seconds), flush=True)
    if status != "pass":
        print("  --- block ---\n" + "".join("  | " + l + "\n" for l in block.text.splitlines()))
        print("  --- output (last lines) ---\n" +
              "".join("  > " + l for l in tail(output, 40).splitlines(True)))
        if hub:
            print("  --- drc-server log (last lines) ---\n" +
                  "".join("  > " + l for l in tail(hub.log, 15).splitlines(True)))
    if keep:
        print("  kept in " + scratch)
    else:
        shutil.rmtree(scratch, ignore_errors=True)
    return status == "pass"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build", help="the build directory (holds server/drc-server, ...)")
    parser.add_argument("--timeout-s", type=float, default=60, help="limit per block")
    parser.add_argument("--keep", action="store_true", help="keep each block's directory")
    args = parser.parse_args()
    build = os.path.abspath(args.build)
    if not os.path.isfile(os.path.join(build, "server", "drc-server")):
        print("no drc-server in %s: build first" % build)
        return 2
    env = base_environment(build)

    blocks, bad = [], 0
    for path in markdown_files():
        for block in marked_blocks(path):
            language = block.info.split()[0]
            if language not in ("sh", "bash"):
                print("%s: FAIL (marked runnable but a `%s` block; only sh and bash run)" %
                      (block.where, language))
                bad += 1
            else:
                blocks.append(block)
    if not blocks and not bad:
        print("FAIL: no block marked runnable in README.md or docs/ (```sh runnable)")
        return 1
    passed = sum(run_block(b, build, env, args.timeout_s, args.keep) for b in blocks)
    failed = len(blocks) - passed + bad
    print("%d runnable block(s): %d passed, %d failed" % (len(blocks) + bad, passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
