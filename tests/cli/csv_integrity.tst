# Integrity of what the imports accept: plausibility ranges with the unit slip named,
# unit-less columns, real ISO 8601 dates, duplicate keys, UTF-8, trials.csv files and pitch
# types, --name-pattern fields, and what-if angles within their joint's range.  A refused
# CSV imports nothing (exit status 1) and lists every problem as FILE:LINE:COL.
$ sh -c 'printf "pitcher,throws,height_m,mass_kg\nP1,R,185,80\nP2,R,1.80,9000\nP3,R,1.9,1e300\n" > s.csv; pitchlab import subjects s.csv'
? 1
! s.csv:2:3: 185 in height_m is outside 1-2.5 m: centimetres? use height_cm
! s.csv:3:4: 9000 in mass_kg is outside 30-250 kg
! s.csv:4:4: 1e+300 in mass_kg is outside 30-250 kg
! s.csv: 3 problems; nothing of the file was imported
$ sh -c 'printf "SELECT count(*) AS n FROM pitcher;\n" > n.sql; pitchlab sql n.sql'
? 0
> 0
$ sh -c 'printf "pitcher,height_cm,mass_lb\nP1,1.85,180\n" > s.csv; pitchlab import subjects s.csv'
? 1
! s.csv:2:2: 1.85 in height_cm (0.0185 m) is outside 1-2.5 m: metres? use height_m
$ sh -c 'printf "pitcher,height,mass\nP1,1.85,80\n" > s.csv; pitchlab import subjects s.csv'
? 1
! s.csv:1:2: column `height` names no unit: write height_UNIT with UNIT m, cm or in
! s.csv:1:3: column `mass` names no unit: write mass_UNIT with UNIT kg or lb
$ sh -c 'printf "pitcher,birth_date,height_m\nP1,2001-02-30,1.8\nP2,02/03/2001,1.8\nP3,yesterday,1.8\nP1,2000-01-01,1.8\n" > s.csv; pitchlab import subjects s.csv'
? 1
! s.csv:2:2: birth_date "2001-02-30" is not a date: write it ISO 8601, YYYY-MM-DD (a day that exists)
! s.csv:3:2: birth_date "02/03/2001" is not a date
! s.csv:4:2: birth_date "yesterday" is not a date
! s.csv:5:1: pitcher "P1" is already on line 2
$ sh -c 'printf "pitcher,level\nP1,Universit\351\n" > s.csv; pitchlab import subjects s.csv'
? 1
! s.csv:2:2: byte 10 of the field (0xE9) is not UTF-8: save the file as CSV UTF-8
# A lab measuring children widens a range; the file then imports.
$ sh -c 'printf "pitcher,height_m,mass_kg\nK1,1.30,25\n" > k.csv; pitchlab import subjects k.csv'
? 1
! k.csv:2:3: 25 in mass_kg is outside 30-250 kg
$ pitchlab param set plausible_mass_kg_min 15
? 0
$ pitchlab import subjects k.csv
? 0
> k.csv: 1 rows imported
# trials.csv: a file twice, a file that does not exist, a pitch without its type, a speed
# nobody throws; every problem of the file is reported.
$ sh -c 'touch a.c3d b_static.c3d; printf "file,pitch_type,ball_speed_mph,session_date\na.c3d,FF,90,2024-05-01\nnone.c3d,FF,90,\nb_static.c3d,,,\n./a.c3d,,200,2024-02-30\n" > t.csv; pitchlab import trials t.csv'
? 1
! t.csv:3:1: no such file: 
! t.csv:5:1: file 
! is already on line 2
! t.csv:5:2: a pitch needs its pitch_type (or kind model, static or rom)
! t.csv:5:3: 200 in ball_speed_mph (89.41 m/s) is outside 5-50 m/s
! t.csv:5:4: session_date "2024-02-30" is not a date
! t.csv: 5 problems; nothing of the file was imported
$ sh -c 'printf "file,speed\na.c3d,90\n" > t2.csv; pitchlab import trials t2.csv'
? 1
! t2.csv:1: no pitch_type column, but 1 rows are pitches
! t2.csv:1:2: column `speed` names no unit
$ sh -c 'printf "SELECT count(*) AS n FROM trial_manifest;\n" > m.sql; pitchlab sql m.sql'
? 0
> 0
$ sh -c 'printf "file,pitch_type,ball_speed_kmh,session_date\na.c3d,FF,140,20240501\nb_static.c3d,,,\n" > t3.csv; pitchlab import trials t3.csv'
? 0
> t3.csv: 2 rows imported
# `pitchlab check` lists what was refused by category (import_error.category): values of
# subjects CSVs are csv, of trials CSVs metadata, a key twice duplicate.
$ pitchlab check
? 0
> import errors, metadata: 6 (the latest 5; all in table import_error)
>   t.csv:5:2: a pitch needs its pitch_type (or kind model, static or rom)
> import errors, csv: 11 (the latest 5; all in table import_error)
>   k.csv:2:3: 25 in mass_kg is outside 30-250 kg
> import errors, duplicate: 2
>   s.csv:5:1: pitcher "P1" is already on line 2
> 0 imported damaged; 19 import errors
# --name-pattern: fields that are not what they say are metadata problems (file refused,
# recorded, exit 1); an unknown field is a usage error.
$ pitchlab synth --out $T/s --pitchers 1 --pitch-types FF --pitches 1 --seed 5
? 0
$ sh -c 'mkdir n; for f in P1_20240501_74_190_1_FF_85 P1_20240501_0_190_2_FF_85 P1_20240501_74_190_x_FF_85 P1_notadate_74_190_3_FF_85 Static01; do cp s/c3d/P001/P001_FF_01.c3d n/$f.c3d; done; pitchlab import c3d --name-pattern "{pitcher}_{session}_{height_in}_{weight_lb}_{pitch}_{type}_{speed}" n'
? 1
> 5 files: 1 imported, 0 replaced, 0 unchanged, 0 changed (not replaced), 4 failed
! P1_20240501_0_190_2_FF_85.c3d: metadata: 0 in height_in (0 m) is outside 1-2.5 m
! P1_20240501_74_190_x_FF_85.c3d: metadata: {pitch} "x" is not a pitch number (1, 2, ...)
! P1_notadate_74_190_3_FF_85.c3d: metadata: {session} "notadate" is not a date (YYYY-MM-DD or YYYYMMDD) or a session number
! Static01.c3d: metadata: "Static01" does not match pattern
$ sh -c 'printf "SELECT count(*) AS n FROM import_error WHERE message LIKE \047metadata:%%\047;\n" > e.sql; pitchlab sql e.sql'
? 0
> 4
$ pitchlab import c3d --name-pattern '{pitcher}_{foo}' n
? 2
! --name-pattern: unknown field {foo} in "{pitcher}_{foo}"
$ pitchlab import c3d --name-pattern '{pitcher}_{height}' n
? 2
! unknown field {height}
# whatif: a changed angle stays within its joint's range (model_param joint_range_*).
$ pitchlab import subjects $T/s/subjects.csv
? 0
$ pitchlab import trials $T/s/trials.csv
? 0
$ pitchlab import c3d $T/s
? 0
# (trial 1, the renamed copy, lacks its session's model trial and is not computed)
$ pitchlab compute
? 1
> dynamics: 2 trial-model pairs: 2 computed
$ sh -c 'printf "SELECT id FROM trial WHERE path LIKE \047%%/s/c3d/P001/P001_FF_01.c3d\047;\n" > id.sql; pitchlab sql id.sql'
? 0
> 2
$ pitchlab whatif --trial 2 --set 'trunk_lean+=1e308deg'
? 2
! change "trunk_lean+=1e308deg" takes trunk_lean to 1e+308 deg
! outside the joint's range -80..80 deg (model_param joint_range_trunk_lean_min_deg, joint_range_trunk_lean_max_deg)
$ pitchlab whatif --trial 2 --set 'elbow_flexion=400deg'
? 2
! takes elbow_flexion to 400 deg
$ pitchlab whatif --trial 2 --set 'elbow_flexion=150deg'
? 0
> elbow_flexion_net
$ pitchlab param set joint_range_elbow_flexion_max_deg 170
? 0
$ pitchlab whatif --trial 2 --set 'elbow_flexion=165deg'
? 0
