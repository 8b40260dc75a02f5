#!/bin/sh
# bench_scale.sh BIN WORKDIR [SIZES] - `make bench-scale`: does the cost per trial stay flat
# as the database grows?  For each size (default 1000 5000 20000 trials) a synthetic cohort
# of that many trials (5 pitch types x 7 pitches + a model trial per pitcher) is generated,
# imported, computed (kinematics and both dynamics models) and fitted (one mixed model on
# pitch_summary), each stage timed.  Printed per size: seconds per trial of import and
# compute, microseconds per row of the fit, and each as a ratio to the smallest size
# measured in the same run (1.00 = a flat line, the target: no stage may scan the whole
# database per trial), database bytes / C3D bytes, and the extrapolated time of a
# 750,000-pitch season on this machine from the largest size's per-trial costs.  Wall time
# is what a user waits; CPU time (user + system, all threads, /usr/bin/time) is printed
# beside it, as on a shared machine the wall time also measures the other load (the load
# average is printed before each size).
set -eu
bin=$1; work=$2; sizes=${3:-1000 5000 20000}
mkdir -p "$work"
now() { date +%s.%N; }
calc() { awk "BEGIN { print $1 }"; }
timed() { # timed CMD...: runs CMD quietly, sets $secs (wall) and $cpu (user + system)
  t0=$(now)
  /usr/bin/time -f '%U %S' -o "$work/.time" "$@" > "$work/.out" 2> "$work/.err" ||
    { echo "bench-scale: $* failed:"; tail -5 "$work/.err"; exit 1; }
  secs=$(calc "$(now) - $t0")
  cpu=$(awk '{ print $1 + $2 }' "$work/.time")
}
echo "cost per trial against database size ($(nproc) cores; ratios against the first size)"
printf '  %7s %9s %9s %11s %9s %9s %9s %8s %9s %9s\n' trials "import" "compute" "fit" "import" "compute" "fit" "db/c3d" \
  "import" "compute"
printf '  %7s %9s %9s %11s %9s %9s %9s %8s %9s %9s\n' "" "ms/trial" "ms/trial" "us/row" "ratio" "ratio" "ratio" "" \
  "cpu ms/tr" "cpu ms/tr"
ref_i=; ref_c=; ref_f=
for n in $sizes; do
  pitchers=$(( (n + 35) / 36 ))
  dir=$work/scale-$n; db=$work/scale-$n.db
  rm -rf "$dir" "$db" "$db-wal" "$db-shm"
  "$bin" synth --out "$dir" --pitchers "$pitchers" --pitch-types FF,CB,SL,CH,CT --pitches 7 --seed 7 > /dev/null
  trials=$(( pitchers * 36 ))
  c3d_bytes=$(find "$dir" -iname '*.c3d' -printf '%s\n' | awk '{ s += $1 } END { print s }')
  "$bin" --db "$db" import subjects "$dir/subjects.csv" > /dev/null
  "$bin" --db "$db" import trials "$dir/trials.csv" > /dev/null
  echo "  ($n trials: load average $(cut -d' ' -f1-3 /proc/loadavg))"
  timed "$bin" --db "$db" import c3d "$dir"; t_i=$secs; c_i=$cpu
  timed "$bin" --db "$db" compute --model both; t_c=$secs; c_c=$cpu
  rows=$("$bin" --db "$db" sql /dev/stdin <<'SQL' | tail -1
SELECT count(*) FROM pitch_summary WHERE max_external_rotation_deg IS NOT NULL;
SQL
)
  timed "$bin" --db "$db" fit --view pitch_summary --formula 'max_external_rotation_deg ~ pitch_type + (1 | pitcher)'
  t_f=$secs
  db_bytes=$(( $(stat -c %s "$db") + $(stat -c %s "$db-wal" 2>/dev/null || echo 0) ))
  ms_i=$(calc "1000 * $t_i / $trials"); ms_c=$(calc "1000 * $t_c / $trials"); us_f=$(calc "1e6 * $t_f / $rows")
  [ -n "$ref_i" ] || { ref_i=$ms_i; ref_c=$ms_c; ref_f=$us_f; }
  printf '  %7d %9.2f %9.2f %11.2f %9.2f %9.2f %9.2f %8.3f %9.2f %9.2f\n' "$trials" "$ms_i" "$ms_c" "$us_f" \
    "$(calc "$ms_i / $ref_i")" "$(calc "$ms_c / $ref_c")" "$(calc "$us_f / $ref_f")" "$(calc "$db_bytes / $c3d_bytes")" \
    "$(calc "1000 * $c_i / $trials")" "$(calc "1000 * $c_c / $trials")"
  last_i=$ms_i; last_c=$ms_c; last_ci=$(calc "1000 * $c_i / $trials"); last_cc=$(calc "1000 * $c_c / $trials"); last_ratio=$(calc "$db_bytes / $c3d_bytes"); last_bytes=$(calc "$c3d_bytes / $trials")
  rm -rf "$dir" "$db" "$db-wal" "$db-shm"
done
season=750000
printf '  a 750,000-pitch season at the largest size'"'"'s per-trial cost: import %.1f h + compute %.1f h on this machine\n' \
  "$(calc "$last_i * $season / 3.6e6")" "$(calc "$last_c * $season / 3.6e6")"
printf '  (CPU: import %.1f h + compute %.1f h, to be divided among the cores or shards);\n' \
  "$(calc "$last_ci * $season / 3.6e6")" "$(calc "$last_cc * $season / 3.6e6")"
printf '  C3D %.0f GB, database %.0f GB at %.2f x\n' "$(calc "$last_bytes * $season / 1e9")" \
  "$(calc "$last_bytes * $season * $last_ratio / 1e9")" "$last_ratio"
