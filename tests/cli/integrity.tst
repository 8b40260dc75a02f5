# Integrity: damaged C3D files refused or accepted knowingly, `--` ending options, two
# computes and an import on one database, a damaged database stopping the command, read-only
# databases (SQLite's mode=ro URI, which holds as root, where chmod does not stop writes:
# this covers how each command opens the file; test_db_integrity mounts one), a file-size
# limit (ulimit -f), and `pitchlab check`.  Files come from `pitchlab synth` in $T; the
# database is $T/pitchlab.db (the cases run in $T).
$ pitchlab synth --out $T/s --pitchers 6 --pitch-types FF,CB --pitches 3 --seed 11
? 0
$ pitchlab import subjects $T/s/subjects.csv && pitchlab import trials $T/s/trials.csv
? 0
# A copy cut inside its data section is refused, naming file, offset and what was lost.
$ mkdir -p $T/cut && head -c 120000 $T/s/c3d/P001/P001_FF_01.c3d > $T/cut/half.c3d && pitchlab import c3d $T/cut/half.c3d
? 1
> 1 files: 0 imported, 0 replaced, 0 unchanged, 0 changed (not replaced), 1 failed
! half.c3d: offset 120000: damaged, data lost: data holds
! (--accept-damaged imports what is complete)
$ pitchlab c3d dump $T/cut/half.c3d
? 0
> warnings:  1 (1 losing data)
> declared [data lost]
$ echo "SELECT message FROM import_error;" > $T/q_errors.sql && pitchlab sql $T/q_errors.sql
? 0
> damaged, data lost: data holds
$ pitchlab import c3d $T/s/c3d/P001 $T/s/c3d/P002 $T/s/c3d/P003
? 0
> 21 files: 21 imported
# --replace never replaces a complete stored trial with a damaged file...
$ head -c 120000 $T/s/c3d/P001/P001_FF_02.c3d > $T/cut.tmp && mv $T/cut.tmp $T/s/c3d/P001/P001_FF_02.c3d && pitchlab import c3d --replace $T/s/c3d/P001/P001_FF_02.c3d
? 1
! P001_FF_02.c3d: offset 120000: damaged, data lost:
! not imported, the stored trial is kept
# ... unless told to, and then it says so per file.
$ pitchlab import c3d --replace --accept-damaged -- $T/s/c3d/P001/P001_FF_02.c3d
? 0
> 1 files: 0 imported, 1 replaced
! P001_FF_02.c3d: offset 120000: damaged: imported what is complete (--accept-damaged); lost: data holds
$ pitchlab check
? 0
> imported damaged (--accept-damaged), lost: data holds
> sound (integrity_check ok, 10 invariants hold); 0 trials with warnings that lose nothing, 1 imported damaged; 2 import errors
# ... and lists what imports refused, by category (import_error.category).
> import errors, damaged: 2
> half.c3d: offset 120000: damaged, data lost: data holds
$ pitchlab help check
? 0
> usage: pitchlab check [--db PATH]
$ pitchlab check extra
? 2
! check takes no arguments
# `--` ends options: a file whose name starts with "-".
$ cp $T/s/c3d/P004/P004_FF_01.c3d $T/-x.c3d && cd $T && pitchlab import c3d --db $T/x.db -- -x.c3d
? 0
> 1 files: 1 imported
$ pitchlab c3d dump -- $T/-x.c3d
? 0
> frames:
# Two computes and an import at once: all finish, every trial is stored once, and each
# trial's kinematics were computed once: by one of the two, or by the compute after them
# for trials the import stored after both had read their work lists (the counts sum to 42).
$ (pitchlab compute --jobs 1 > $T/c1 2>&1; echo "c1 status $?" >> $T/c1) & (pitchlab compute --jobs 1 > $T/c2 2>&1; echo "c2 status $?" >> $T/c2) & pitchlab import c3d $T/s/c3d > $T/i 2>&1; echo "import status $?"; wait; cat $T/c1 $T/c2 $T/i
? 0
> import status 0
> c1 status 0
> c2 status 0
> 42 files: 21 imported, 0 replaced, 21 unchanged
< database is locked
$ pitchlab compute > $T/c3 && cat $T/c3 && awk '/^kinematics:/ { n += $4 } END { print "kinematics computed: " n }' $T/c1 $T/c2 $T/c3
? 0
> kinematics computed: 42
$ echo "SELECT (SELECT count(*) FROM trial) || ' trials, ' || (SELECT count(*) FROM trial_kinematics) || ' kinematics rows, ' || (SELECT count(*) FROM trial_dynamics) || ' dynamics rows';" > $T/q_once.sql && pitchlab sql $T/q_once.sql
? 0
> 42 trials, 42 kinematics rows, 42 dynamics rows
# A damaged page that the kinematics read as "no markers" (the marker table's root page
# overwritten, in a copy): the failure would replace good kinematics, so the file is checked
# first, and compute stops naming the page.
$ cp $T/pitchlab.db $T/m.db && echo "SELECT rootpage FROM sqlite_master WHERE name = 'marker';" > $T/q_mroot.sql && pitchlab sql --db $T/m.db $T/q_mroot.sql | tail -1 > $T/mroot && echo "PRAGMA page_size;" > $T/q_ps.sql && pitchlab sql --db $T/m.db $T/q_ps.sql | tail -1 > $T/ps && head -c $(cat $T/ps) /dev/urandom > $T/junk && dd if=$T/junk of=$T/m.db bs=$(cat $T/ps) seek=$(( $(cat $T/mroot) - 1 )) conv=notrunc 2>/dev/null && echo "marker root page $(cat $T/mroot)"
? 0
> marker root page
$ pitchlab compute --force --model none --db $T/m.db
? 1
! m.db is damaged (page
$ echo "SELECT count(*) || ' ok kinematics' FROM trial_kinematics WHERE status = 'ok';" > $T/q_kok.sql && pitchlab sql --db $T/m.db $T/q_kok.sql
? 0
> 42 ok kinematics
# A damaged page (anthropometrics' root page overwritten): check names it, compute stops
# with the damage instead of storing "no body mass" failures over good moments.
$ echo "SELECT rootpage FROM sqlite_master WHERE name = 'anthropometrics';" > $T/q_root.sql && pitchlab sql $T/q_root.sql | tail -1 > $T/root && echo "SELECT count(*) FROM trial_dynamics WHERE status = 'ok';" > $T/q_ok.sql && pitchlab sql $T/q_ok.sql | tail -1 > $T/ok_before && echo "PRAGMA page_size;" > $T/q_ps.sql && pitchlab sql $T/q_ps.sql | tail -1 > $T/ps && head -c $(cat $T/ps) /dev/urandom > $T/junk && dd if=$T/junk of=$T/pitchlab.db bs=$(cat $T/ps) seek=$(( $(cat $T/root) - 1 )) conv=notrunc 2>/dev/null && echo "root page $(cat $T/root)"
? 0
> root page
$ pitchlab check
? 1
! pitchlab.db is damaged:
$ pitchlab compute --force
? 1
! is damaged (page
! run `pitchlab check`, restore a copy
$ pitchlab sql $T/q_ok.sql | tail -1 > $T/ok_after; cmp $T/ok_before $T/ok_after && echo "ok moments kept: $(cat $T/ok_after)"
? 0
> ok moments kept: 42
# A database cut short is damaged, not "not an SQLite database"; another file is that.
$ head -c 50 $T/pitchlab.db > $T/short.db && pitchlab param list --db $T/short.db
? 1
! short.db is damaged (cut to 50 bytes): run `pitchlab check`, restore a copy
$ head -c 8192 $T/pitchlab.db > $T/cut.db && pitchlab check --db $T/cut.db
? 1
! cut.db is damaged
$ printf 'not a database at all, but longer than one hundred bytes so that SQLite reads its header and refuses it.....\n' > $T/text.db && pitchlab param list --db $T/text.db
? 1
! text.db: not an SQLite database
# Read-only: reading commands work, writing ones name the file and the cause.
$ pitchlab init --db $T/ro.db && pitchlab import subjects --db $T/ro.db $T/s/subjects.csv && pitchlab param list --db "file:$T/ro.db?mode=ro"
? 0
> filter_cutoff_hz
$ pitchlab check --db "file:$T/ro.db?mode=ro"
? 0
> sound
$ pitchlab report --db "file:$T/ro.db?mode=ro" --out $T/rep --no-pdf
? 0
> report.html
$ pitchlab param set filter_cutoff_hz 12 --db "file:$T/ro.db?mode=ro"
? 1
! ro.db is read-only: check its permissions, its folder's and the mount
# A file-size limit is a write error per file, not a kill by SIGXFSZ.
$ pitchlab init --db $T/small.db > /dev/null && (ulimit -f 1200; pitchlab import c3d --db $T/small.db $T/s/c3d/P005 $T/s/c3d/P006); echo "status $?"
> status 1
! the file-size limit (ulimit -f) is
! files were not imported
