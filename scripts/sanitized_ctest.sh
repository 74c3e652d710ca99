#!/usr/bin/env bash
# ctest for a sanitizer build: every test runs once, and a test whose only failure is LeakSanitizer's
# own tracer crashing at process exit ("Tracer caught signal 11" then "LeakSanitizer has encountered a
# fatal error") runs once more. That crash is the sanitizer runtime's, not a verdict on the code: its
# stop-the-world thread races threads that are exiting (here Mesa's llvmpipe workers), and it prints no
# leak report. A test that fails any other way, or fails the same way twice, fails the build; a real
# leak prints "ERROR: LeakSanitizer: detected memory leaks" and is never run again.
#   usage: scripts/sanitized_ctest.sh BUILD_DIR [ctest options...]
set -euo pipefail
build=$1
shift
junit=$(mktemp)
trap 'rm -f "$junit"' EXIT
if ctest --test-dir "$build" --output-junit "$junit" "$@"; then exit 0; fi
# The failed tests, as an anchored regular expression, when each one's output has the tracer's crash
# and no leak report; nothing (and exit 1) when any failed otherwise.
rerun=$(/usr/bin/python3 - "$junit" <<'PY'
import re, sys
import xml.etree.ElementTree as ET
failed, other = [], []
for case in ET.parse(sys.argv[1]).getroot().iter("testcase"):
    if case.get("status") != "fail":
        continue
    out = "".join(case.itertext())
    crash = "Tracer caught signal" in out and "LeakSanitizer has encountered a fatal error" in out
    leak = "detected memory leaks" in out
    (failed if crash and not leak else other).append(case.get("name"))
if other or not failed:
    sys.exit(1)
print("^(" + "|".join(re.escape(name) for name in failed) + ")$")
PY
) || exit 1
echo "== LeakSanitizer's tracer crashed at exit in: $rerun; those tests run once more"
ctest --test-dir "$build" --output-on-failure -R "$rerun"
