#!/usr/bin/env bash
# Checks drc's lock annotations (ABSL_GUARDED_BY, ABSL_EXCLUSIVE_LOCKS_REQUIRED, ... on
# absl::Mutex) with clang's -Wthread-safety: every source file of the build that uses them, or
# whose own header does, is parsed with clang (-fsyntax-only, the build's own flags from
# compile_commands.json) and any thread-safety warning fails the run. Needs a configured and
# built build/ (or $DRC_BUILD_DIR: the generated protobuf headers). deploy/test.sh runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 - "${DRC_BUILD_DIR:-build}" "${DRC_JOBS:-$(nproc)}" <<'EOF'
import concurrent.futures, json, os, re, shlex, subprocess, sys, time

build, jobs = sys.argv[1], int(sys.argv[2])
root = os.getcwd()
ANNOTATION = re.compile(rb"ABSL_(GUARDED_BY|PT_GUARDED_BY|EXCLUSIVE_LOCKS_REQUIRED|"
                        rb"SHARED_LOCKS_REQUIRED|LOCKS_EXCLUDED|LOCKABLE|SCOPED_LOCKABLE)")

def annotated(path):
    stem, _ = os.path.splitext(path)
    for candidate in (path, stem + ".h"):
        if os.path.exists(candidate) and ANNOTATION.search(open(candidate, "rb").read()):
            return True
    return False

def clang_command(entry):
    args = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    out = ["clang++"]
    skip = False
    for a in args[1:]:
        if skip:
            skip = False
            continue
        if a == "-o":
            skip = True
            continue
        if a.startswith("-W") or a == "-c" or a.startswith("-fsanitize"):
            continue
        out.append(a)
    # Only the analysis's own warnings, as errors; -fsyntax-only: no code is generated.
    return out + ["-fsyntax-only", "-Wno-everything", "-Wthread-safety", "-Werror"]

entries = [e for e in json.load(open(os.path.join(build, "compile_commands.json")))
           if e["file"].startswith(root) and "/gen/" not in e["file"] and annotated(e["file"])]
seen, unique = set(), []
for e in entries:  # a file compiled into two targets is checked once
    if e["file"] not in seen:
        seen.add(e["file"])
        unique.append(e)
if not unique:
    sys.exit("thread_safety.sh: no annotated source files found in %s" % build)

def check(entry):
    run = subprocess.run(clang_command(entry), cwd=entry["directory"], capture_output=True,
                         text=True)
    return entry["file"], run.returncode, run.stderr

start = time.monotonic()
failed = 0
with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
    for path, rc, stderr in pool.map(check, unique):
        if rc != 0:
            failed += 1
            print("thread_safety.sh: %s\n%s" % (os.path.relpath(path, root), stderr))
print("thread_safety.sh: %d annotated files checked with clang -Wthread-safety in %.0f s, "
      "%d with findings" % (len(unique), time.monotonic() - start, failed))
sys.exit(1 if failed else 0)
EOF
