#!/bin/sh
# bench_pipeline.sh BIN WORKDIR - `make bench`, pipeline part (issues 4, 5 and 6, "Speed"
# and "Scale"): the full-scale synthetic cohort (181 pitchers x 5 pitch types x 7 pitches
# + a model trial each) through every stage in one run, each timed with its peak memory:
# synth, import, kinematics, dynamics (both models), the study plan's fits, report.  Kinematics and
# dynamics are also given as ratios to the import of the same trials, and the whole
# import + compute + fits + report against a 3-minute target.  The floor: the same C3D files
# inserted as plain BLOBs into a fresh SQLite table (the sqlite3 shell's readfile(), one
# transaction per file, the database settings pitchlab uses), and every stage and the whole
# (synth to report, as `pitchlab demo --full` runs them) as a ratio to it and against the 60 s
# target of `demo --full`.
set -eu
bin=$1; work=$2
mkdir -p "$work"
cohort=$work/cohort; db=$work/cohort.db
cores=$(nproc)
now() { date +%s.%N; }
calc() { awk "BEGIN { print $1 }"; }
step() { # step NAME CMD...: runs CMD, records seconds, peak RSS (MB) and CPU seconds in $secs, $rss, $cpu
  # With partial=1 exit status 1 (pitchlab's "done, with some parts
  # reported as not done", e.g. plan steps a cohort cannot fit) is counted, not a failure.
  name=$1; shift
  t0=$(now)
  st=0
  if [ -x /usr/bin/time ]; then # GNU time (Debian package time) gives the peak RSS and CPU time
    /usr/bin/time -f '%M %U %S' -o "$work/.rss" "$@" > "$work/.out" 2> "$work/.err" || st=$?
  else
    echo 0 0 0 > "$work/.rss"
    "$@" > "$work/.out" 2> "$work/.err" || st=$?
  fi
  if [ $st -ne 0 ] && ! { [ "${partial:-0}" = 1 ] && [ $st -eq 1 ]; }; then
    echo "bench: $name failed:"; tail -5 "$work/.err"; exit 1
  fi
  [ $st -eq 0 ] || echo "  ($name: exit status 1, $(grep -c 'not fitted' "$work/.err" || true) plan steps not fitted, as reported)"
  sed -i '/^[0-9]/!d' "$work/.rss" # GNU time puts "Command exited with non-zero status" first
  secs=$(calc "$(now) - $t0")
  rss=$(( $(cut -d' ' -f1 "$work/.rss") / 1024 ))
  cpu=$(awk '{ print $2 + $3 }' "$work/.rss")
  # CPU time (user + system, all threads) beside the wall time: on a shared machine the wall
  # time also measures the other load.
  printf '  %-28s %8.1f s   cpu %7.1f s   peak %5d MB   (load %s)\n' "$name" "$secs" "$cpu" "$rss" \
    "$(cut -d' ' -f1 /proc/loadavg)"
}
echo "full-scale cohort ($cores cores)"
t_syn=; c_syn=
if [ ! -f "$cohort/trials.csv" ]; then
  # As `pitchlab demo --full` synthesises it (with EMG).
  step "synth" "$bin" synth --out "$cohort" --pitchers 181 --pitch-types FF,CB,SL,CH,CT --pitches 7 --seed 1 --emg
  t_syn=$secs; c_syn=$cpu
else
  echo "  synth                        (kept from an earlier run: $cohort)"
fi
# The floor: the same bytes as plain BLOBs, one transaction per file, as the import commits.
floor_db=$work/floor.db
rm -f "$floor_db" "$floor_db-wal" "$floor_db-shm" "$work/floor.sql"
{
  echo "PRAGMA page_size = 16384; PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;"
  echo "PRAGMA wal_autocheckpoint = 4096; CREATE TABLE blob_floor(id INTEGER PRIMARY KEY, path TEXT, data BLOB);"
  find "$cohort" -iname '*.c3d' | sort | sed "s/'/''/g; s/.*/BEGIN; INSERT INTO blob_floor(path, data) VALUES ('&', readfile('&')); COMMIT;/"
} > "$work/floor.sql"
step "floor (C3D as plain BLOBs)" sqlite3 -batch "$floor_db" ".read $work/floor.sql"; t_floor=$secs; c_floor=$cpu
rm -f "$floor_db" "$floor_db-wal" "$floor_db-shm" "$work/floor.sql"
rm -f "$db" "$db-wal" "$db-shm"
"$bin" init --db "$db" > /dev/null
"$bin" import subjects --db "$db" "$cohort/subjects.csv" > /dev/null
"$bin" import trials --db "$db" "$cohort/trials.csv" > /dev/null
step "import c3d" "$bin" import c3d --db "$db" "$cohort"; t_import=$secs; c_import=$cpu; m=$rss
step "compute kinematics" "$bin" compute --db "$db" --model none; t_kin=$secs; c_kin=$cpu; [ $rss -gt $m ] && m=$rss
step "compute dynamics (both)" "$bin" compute --db "$db" --model both; t_dyn=$secs; c_dyn=$cpu; [ $rss -gt $m ] && m=$rss
# Storage: the database after import and compute --model both (its WAL included), by table.
c3d_bytes=$(find "$cohort" -iname '*.c3d' -printf '%s\n' | awk '{ s += $1 } END { printf "%d", s }')
db_bytes=$(( $(stat -c %s "$db") + $(stat -c %s "$db-wal" 2>/dev/null || echo 0) ))
printf '  storage after import + compute: database %d bytes / C3D %d bytes = %.3f (target 1.25)\n' \
  "$db_bytes" "$c3d_bytes" "$(calc "$db_bytes / $c3d_bytes")"
"$bin" sql /dev/stdin --db "$db" <<'SQL' 2>/dev/null | sed 's/^/    /' || true
SELECT name, round(100.0 * sum(pgsize) / (SELECT sum(pgsize) FROM dbstat), 1) AS pct_of_database
FROM dbstat GROUP BY name ORDER BY sum(pgsize) DESC LIMIT 8;
SQL
partial=1; step "study plan (fit --plan)" "$bin" fit --plan --db "$db"; partial=0; t_fit=$secs; c_fit=$cpu; [ $rss -gt $m ] && m=$rss
step "report (tables, figures, PDF)" "$bin" report --db "$db" --out "$work/report"; t_rep=$(calc "$secs + $t_fit"); t_report=$secs; c_report=$cpu; [ $rss -gt $m ] && m=$rss
frames=$("$bin" sql /dev/stdin --db "$db" <<'SQL' | tail -1
SELECT sum(frames) FROM trial_kinematics WHERE status = 'ok';
SQL
)
size=$(( $(stat -c %s "$db") / 1048576 ))
c3d_mb=$(( $(find "$cohort" -iname '*.c3d' -printf '%s\n' | awk '{ s += $1 } END { printf "%d", s }') / 1048576 ))
total=$(calc "$t_import + $t_kin + $t_dyn + $t_rep")
echo "  frames: $frames; database: $size MB = $(calc "$size / $c3d_mb") x the $c3d_mb MB of C3D files"
printf '  kinematics: %.0f frames/s per core; %.2f x the import time\n' \
  "$(calc "$frames / ($t_kin * $cores)")" "$(calc "$t_kin / $t_import")"
printf '  dynamics:   %.0f frames/s per core (two models); %.2f x the import time\n' \
  "$(calc "$frames / ($t_dyn * $cores)")" "$(calc "$t_dyn / $t_import")"
printf '  import + compute + report: %.1f s = %.2f x the 180 s target; peak memory %d MB = %.2f x the 2 GB target\n' \
  "$total" "$(calc "$total / 180")" "$m" "$(calc "$m / 2048")"
# Every stage, and the whole from synthesis to the report, as a ratio to the floor (wall time
# to the floor's wall time, CPU time to its CPU time) and against demo --full's 60 s.
echo "  against the floor (the C3D bytes as plain BLOBs: $(printf '%.1f' "$t_floor") s wall, $(printf '%.1f' "$c_floor") s CPU):"
ratio() { # ratio NAME WALL CPU
  printf '    %-28s %7.1f s = %6.2f x floor   cpu %7.1f s = %6.2f x floor\n' "$1" "$2" "$(calc "$2 / $t_floor")" \
    "$3" "$(calc "$3 / ($c_floor > 0 ? $c_floor : 1e-9)")"
}
[ -n "$t_syn" ] && ratio "synth" "$t_syn" "$c_syn"
ratio "import c3d" "$t_import" "$c_import"
ratio "compute kinematics" "$t_kin" "$c_kin"
ratio "compute dynamics (both)" "$t_dyn" "$c_dyn"
ratio "study plan (fit --plan)" "$t_fit" "$c_fit"
ratio "report" "$t_report" "$c_report"
w_all=$(calc "${t_syn:-0} + $t_import + $t_kin + $t_dyn + $t_fit + $t_report")
c_all=$(calc "${c_syn:-0} + $c_import + $c_kin + $c_dyn + $c_fit + $c_report")
ratio "whole$([ -n "$t_syn" ] || echo ' (synth kept, not in it)')" "$w_all" "$c_all"
printf '  whole: %.1f s wall = %.2f x the 60 s target of demo --full; %.1f s CPU = %.2f x the %d s of %d cores in 60 s (load %s)\n' \
  "$w_all" "$(calc "$w_all / 60")" "$c_all" "$(calc "$c_all / (60 * $cores)")" "$((60 * cores))" "$cores" \
  "$(cut -d' ' -f1 /proc/loadavg)"
