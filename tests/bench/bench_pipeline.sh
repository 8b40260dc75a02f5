#!/bin/sh
# bench_pipeline.sh BIN WORKDIR - `make bench`, pipeline part (issues 4, 5 and 6, "Speed"
# and "Scale"): the full-scale synthetic cohort (181 pitchers x 5 pitch types x 7 pitches
# + a model trial each) through every stage in one run, each timed with its peak memory:
# synth, import, kinematics, dynamics (both models), the study plan's fits, report.  Kinematics and
# dynamics are also given as ratios to the import of the same trials, and the whole
# import + compute + fits + report against a 3-minute target.
set -eu
bin=$1; work=$2
mkdir -p "$work"
cohort=$work/cohort; db=$work/cohort.db
cores=$(nproc)
now() { date +%s.%N; }
calc() { awk "BEGIN { print $1 }"; }
step() { # step NAME CMD...: runs CMD, records seconds, peak RSS (MB) and CPU seconds in $secs, $rss, $cpu
  name=$1; shift
  t0=$(now)
  if [ -x /usr/bin/time ]; then # GNU time (Debian package time) gives the peak RSS and CPU time
    /usr/bin/time -f '%M %U %S' -o "$work/.rss" "$@" > "$work/.out" 2> "$work/.err" || { echo "bench: $name failed:"; tail -5 "$work/.err"; exit 1; }
  else
    echo 0 0 0 > "$work/.rss"
    "$@" > "$work/.out" 2> "$work/.err" || { echo "bench: $name failed:"; tail -5 "$work/.err"; exit 1; }
  fi
  secs=$(calc "$(now) - $t0")
  rss=$(( $(cut -d' ' -f1 "$work/.rss") / 1024 ))
  cpu=$(awk '{ print $2 + $3 }' "$work/.rss")
  # CPU time (user + system, all threads) beside the wall time: on a shared machine the wall
  # time also measures the other load.
  printf '  %-28s %8.1f s   cpu %7.1f s   peak %5d MB   (load %s)\n' "$name" "$secs" "$cpu" "$rss" \
    "$(cut -d' ' -f1 /proc/loadavg)"
}
echo "full-scale cohort ($cores cores)"
if [ ! -f "$cohort/trials.csv" ]; then
  step "synth" "$bin" synth --out "$cohort" --pitchers 181 --pitch-types FF,CB,SL,CH,CT --pitches 7 --seed 1
else
  echo "  synth                        (kept from an earlier run: $cohort)"
fi
rm -f "$db" "$db-wal" "$db-shm"
"$bin" init --db "$db" > /dev/null
"$bin" import subjects --db "$db" "$cohort/subjects.csv" > /dev/null
"$bin" import trials --db "$db" "$cohort/trials.csv" > /dev/null
step "import c3d" "$bin" import c3d --db "$db" "$cohort"; t_import=$secs; m=$rss
step "compute kinematics" "$bin" compute --db "$db" --model none; t_kin=$secs; [ $rss -gt $m ] && m=$rss
step "compute dynamics (both)" "$bin" compute --db "$db" --model both; t_dyn=$secs; [ $rss -gt $m ] && m=$rss
# Storage: the database after import and compute --model both (its WAL included), by table.
c3d_bytes=$(find "$cohort" -iname '*.c3d' -printf '%s\n' | awk '{ s += $1 } END { printf "%d", s }')
db_bytes=$(( $(stat -c %s "$db") + $(stat -c %s "$db-wal" 2>/dev/null || echo 0) ))
printf '  storage after import + compute: database %d bytes / C3D %d bytes = %.3f (target 1.25)\n' \
  "$db_bytes" "$c3d_bytes" "$(calc "$db_bytes / $c3d_bytes")"
"$bin" sql /dev/stdin --db "$db" <<'SQL' 2>/dev/null | sed 's/^/    /' || true
SELECT name, round(100.0 * sum(pgsize) / (SELECT sum(pgsize) FROM dbstat), 1) AS pct_of_database
FROM dbstat GROUP BY name ORDER BY sum(pgsize) DESC LIMIT 8;
SQL
step "study plan (fit --plan)" "$bin" fit --plan --db "$db"; t_fit=$secs; [ $rss -gt $m ] && m=$rss
step "report (tables, figures, PDF)" "$bin" report --db "$db" --out "$work/report"; t_rep=$(calc "$secs + $t_fit"); [ $rss -gt $m ] && m=$rss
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
