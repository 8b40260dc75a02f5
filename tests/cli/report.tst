# the report's study plan and the read-only report
$ pitchlab demo
? 2
> usage: pitchlab demo --dir DIR
$ pitchlab demo --full
? 2
! demo needs --dir DIR
$ pitchlab fit --plan --list
? 0
> t4_net
> t2_gh_external_rotation_mer
$ pitchlab fit --plan --step no_such_step
? 1
! the plan has no step no_such_step
$ sh -c 'printf -- "-- compare: x | v | y\n" > bad.sql; pitchlab fit --plan bad.sql'
? 1
! bad.sql:1: `-- compare:` takes LABEL | VIEW | OUTCOME | BY | GROUP
$ sh -c 'printf -- "SELECT 1;\n" > none.sql; pitchlab fit --plan none.sql'
? 2
! none.sql names no
$ pitchlab fit --plan missing.sql
? 1
! missing.sql: cannot open the plan file
# an empty database: every fit is missing, the report names the step and changes nothing
$ sh -c 'pitchlab --db r.db init >/dev/null && cp r.db before.db && pitchlab --db r.db report --out r --no-pdf && cmp r.db before.db && echo same'
? 0
> same
> r/report.html: 12 tables
# with no data no step can be fitted: the report says why instead of sending the reader to fit --plan
$ sh -c 'pitchlab --db r.db report --out r2 --no-pdf 2>&1 >/dev/null | grep -c "cannot be fitted, .* no usable rows: .*(no row of "'
? 0
> 6
$ sh -c 'pitchlab --db r.db report --out r2 --no-pdf 2>&1 >/dev/null | grep -c "fit --plan"; true'
? 0
> 0
# a plan on no data fits nothing (exit 1, each step's reason), and the report draws no figure
$ sh -c 'pitchlab --db r.db fit --plan 2>/dev/null; echo "status $?"; pitchlab --db r.db report --out r3 --no-pdf >/dev/null 2>&1; grep -q "Figure 1" r3/report.md || echo "no figure"'
? 0
> 0 steps fitted
> status 1
> no figure
$ sh -c 'pitchlab --db r.db report --out r4 --no-pdf >/dev/null 2>&1; grep -o "pitchlab simulate --trial ID --free elbow_flexion. fills" r4/report.md'
? 0
> pitchlab simulate --trial ID --free elbow_flexion` fills
