#!/bin/sh
# demo_same.sh OLD_PITCHLAB NEW_PITCHLAB: runs `pitchlab demo` with each binary and compares
# the report's tables: every CSV byte for byte, and report.md with its generation timestamps
# masked (the only text that changes from run to run).  Exit 0 when the tables are the same.
# The check a restructuring passes ("no behaviour change"): see README, "Layout".
set -eu
[ $# -eq 2 ] || { echo "usage: $0 OLD_PITCHLAB NEW_PITCHLAB" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/pitchlab-demo-same.XXXXXX")
trap 'rm -rf "$work"' EXIT
for side in old new; do
  if [ $side = old ]; then bin=$1; else bin=$2; fi
  "$bin" demo --dir "$work/$side" > "$work/$side.log" 2>&1 || { echo "$side: demo failed (log follows)" >&2; tail -20 "$work/$side.log" >&2; exit 1; }
  sed -E 's/[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z/TIMESTAMP/g' "$work/$side/report/report.md" > "$work/$side.md"
done
status=0
for f in "$work"/old/report/*.csv; do
  n=$(basename "$f")
  if ! cmp -s "$f" "$work/new/report/$n"; then echo "differs: $n" >&2; status=1; fi
done
for f in "$work"/new/report/*.csv; do
  [ -e "$work/old/report/$(basename "$f")" ] || { echo "new table: $(basename "$f")" >&2; status=1; }
done
cmp -s "$work/old.md" "$work/new.md" || { echo "differs: report.md (timestamps masked)" >&2; status=1; }
[ $status -eq 0 ] && echo "demo tables identical: $(ls "$work"/old/report/*.csv | wc -l) CSV files and report.md"
exit $status
