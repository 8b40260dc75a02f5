/* main.c - the pitchlab command line: look the command up, run it, map the result to an
 * exit status (0 success, 1 failure or partial failure, 2 bad usage).  Everything else lives
 * in the handlers (src/cmd_*.c) and the stages they call. */
#include <gsl/gsl_errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cmd/cli.h"
#include "base/version.h"

const struct cmd_cli_command cmd_cli_commands[] = {
    {"help", cmd_help, "list the commands, or print one command's usage",
     "usage: pitchlab help [COMMAND]\n\nexample: pitchlab help import\n", 0},
    {"init", cmd_init, "create (or migrate) a pitchlab database",
     "usage: pitchlab init [--db PATH]\n\n"
     "Creates the database (default ./pitchlab.db, or $PITCHLAB_DB) with every table, the\n"
     "model parameters of MODEL.md and the analysis views; on an existing pitchlab database it\n"
     "applies the migrations this version brings.  Other commands create the database too.\n\n"
     "example: pitchlab init --db study.db\n", 0},
    {"import", cmd_import, "import C3D files, trials/subjects/marker-map CSVs, or any CSV table",
     "usage: pitchlab import c3d [--replace] [--accept-damaged] [--name-pattern PATTERN] [--jobs N] PATH...\n"
     "       pitchlab import trc [--replace] [--name-pattern PATTERN] [--jobs N] PATH...\n"
     "       pitchlab import trials FILE.csv\n"
     "       pitchlab import subjects FILE.csv\n"
     "       pitchlab import markers [--name MAP] FILE.csv\n"
     "       pitchlab import table NAME FILE.csv\n\n"
     "c3d: files and directories (recursively, *.c3d in any case); each trial is imported whole\n"
     "or not at all; an unchanged file is skipped; a changed file under the same path is\n"
     "reported and replaced only with --replace; a bad file is recorded in import_error and\n"
     "skipped.  A damaged file (data section cut short, parameter records or labels lost) is\n"
     "refused the same way, naming what was lost; --accept-damaged imports what is complete,\n"
     "says so per file and keeps what was lost in trial.damage.  Warnings that lose nothing\n"
     "are counted per kind on stderr and listed by `pitchlab check`.  --name-pattern takes pitcher, session and pitch from the file name, e.g.\n"
     "'{pitcher}_{session}_{height_in}_{weight_lb}_{pitch}_{type}_{speed}'; a name that does not\n"
     "match, or a field that is not what it says, refuses the file (a metadata problem);\n"
     "{_name} skips a part of the name, an unknown field is a usage error.\n"
     "trc: TRC marker files (OpenSim, OpenCap, Pose2Sim; *.trc in directories) the same way;\n"
     "an error names the line and column.\n"
     "trials: columns file, pitcher, session_date, pitch_type, pitch_number,\n"
     "ball_speed_mps or ball_speed_mph, kind (pitch, model, static, rom).\n"
     "subjects: columns pitcher, throws (R/L), height_m|height_cm|height_in, mass_kg|mass_lb,\n"
     "and optional birth_date, age, level, elbow_width_m, wrist_width_m, other lengths.\n"
     "markers: a marker map, columns label and model.\n"
     "table: any CSV into a plain table NAME (numbers as numbers, empty cells NULL).\n"
     "trials and subjects files are checked whole: values within model_param plausible_*\n"
     "(the likely unit slip named), ISO 8601 dates, no key twice, existing files, a pitch_type\n"
     "for each pitch; every problem is listed as FILE:LINE:COL and a file with any is not\n"
     "imported (exit status 1).\n"
     "--shard K/N (c3d, trials, subjects): only the K-th of N partitions by pitcher, for a\n"
     "cohort spread over machines (import trials first: a file's pitcher comes from the\n"
     "--name-pattern or the trials CSV; a file neither names is in no shard); the shard\n"
     "databases are combined with `pitchlab merge`.\n\n"
     "example: pitchlab import c3d --db study.db /data/pitching/2024\n", 1},
    {"c3d", cmd_c3d, "decode one C3D file and print what it holds",
     "usage: pitchlab c3d dump FILE [--json]\n"
     "       pitchlab c3d write-events --trial ID --out FILE.c3d [--db PATH]\n\n"
     "write-events: a copy of the trial's C3D file (re-encoded as Intel floating point) whose EVENT\n"
     "group also holds the computed events: Foot Strike (context: the lead side), MER, Ball Release\n"
     "and MIR (context General), so Nexus and Visual3D show them.\n"
     "Prints a readable summary, or with --json the layout of the ezc3d reference dumps\n"
     "(header, parameters, data.point_frames, point_invalid_counts, analog_first10).\n\n"
     "example: pitchlab c3d dump trial01.c3d --json\n", 1},
    {"param", cmd_param, "list or change the model parameters",
     "usage: pitchlab param list [--db PATH]\n"
     "       pitchlab param set NAME VALUE [--db PATH]\n\n"
     "Every constant of the model (MODEL.md) lives in the model_param table with its unit and\n"
     "source.  A later `pitchlab compute` recomputes what a changed parameter affects.\n\n"
     "example: pitchlab param set filter_cutoff_hz 12\n", 1},
    {"sql", cmd_sql, "run the statements of an SQL file (e.g. CREATE VIEW for a study)",
     "usage: pitchlab sql FILE.sql [--db PATH]\n\n"
     "Runs every statement of FILE.sql in one transaction, printing the rows of any SELECT as\n"
     "CSV; on an error nothing is changed.\n\n"
     "example: pitchlab sql my_study_views.sql\n", 1},
    {"fit", cmd_fit, "fit a linear mixed model to a view: fixed effects, df, variance components, Type III, pairwise",
     "usage: pitchlab fit --view NAME --formula 'Y ~ X + (1 | G)' [--ml]\n"
     "                    [--ddf satterthwaite|kenward-roger|containment] [--name LABEL]\n"
     "                    [--relevel FACTOR=LEVEL]... [--levels FACTOR=A,B,...]... [--json] [--db PATH]\n"
     "                    [--decompose X --group G] [--confint wald|profile] [--level 0.95]\n"
     "                    [--at X=V]... [--trend X] [--adjust tukey|bonferroni|holm|sidak|none]\n"
     "                    [--weights COLUMN] [--residuals]\n"
     "       pitchlab fit --view NAME --outcome Y --decompose X --group G\n"
     "       pitchlab fit --compare NAME1 NAME2 [--json]\n"
     "       pitchlab fit --plan [FILE] [--step LABEL] [--list] [--db PATH]\n\n"
     "--plan runs a study plan once: the report's fits (the `-- fit:` and `-- compare:` headers of\n"
     "reports/*.sql), or those of FILE (same syntax; its views are made on this connection only).\n"
     "Each step is stored under its LABEL and replaces that label's earlier fit; a step that\n"
     "cannot be fitted is reported and the others run.  --step runs one step, --list lists them.\n"
     "`pitchlab report` reads these results and names the step to run when one is missing.\n\n"
     "Reads the columns the formula names from view (or table) NAME, drops rows with NULL in any\n"
     "of them (and says how many), and fits by REML (--ml: maximum likelihood).  Formulas are\n"
     "R/lme4's: main effects, a:b, a*b, -1 / 0 +, I(x / 10), factor(x), (1 | g), (x | g),\n"
     "(1 | g) + (0 + x | g), crossed (1 | a) + (1 | b) and nested (1 | a/b).  Text columns and\n"
     "factor(x) are categorical with treatment contrasts; the reference is the first level in\n"
     "sort order unless --relevel (that level first) or --levels (these levels first) says\n"
     "otherwise.  Prints fixed effects with Satterthwaite df (plus Kenward-Roger or SAS\n"
     "containment df with --ddf), variance components, (RE)ML criterion, logLik, AIC, BIC, Type\n"
     "III F tests, and emmeans with pairwise contrasts (unadjusted and Tukey) of every\n"
     "categorical main effect.  Everything is stored in the fit tables (fit, fit_fixef,\n"
     "fit_varcomp, fit_anova, fit_emmeans, fit_pairwise; view fit_summary) under the fit's id.\n"
     "--json prints the layout of the lme4 reference records (fixef[], varcorr.table[], ...).\n"
     "Also: R^2 (marginal, conditional) and the ICC of each grouping; BLUPs (fit_ranef).  Without\n"
     "a random term the formula is a linear model (lm).  within(x, g) / between(x, g) in a formula\n"
     "are x minus its group mean and that mean; --decompose X --group G adds both and tests that\n"
     "their slopes are equal.  --confint: Wald or profile-likelihood intervals (lme4 confint);\n"
     "--weights: prior weights (lm, lmer weights =);\n"
     "--at X=V: emmeans at that value; --trend X: the slope of X per level (emtrends); --adjust:\n"
     "the pairwise adjustment shown besides Tukey; --residuals: store fitted values and residuals\n"
     "(fit_obs; the report draws them).  --compare: likelihood-ratio test of two stored fits,\n"
     "refitted by ML (lme4 anova).\n\n"
     "example: pitchlab fit --view pitch_trial --formula 'ball_speed_mps ~ I(mass_kg / 10) + (1 | pitcher)'\n", 1},
    {"compare", cmd_compare, "compare an outcome across the levels of a factor (e.g. pitch types) within groups",
     "usage: pitchlab compare --view NAME --outcome Y --by FACTOR --group G [--ml]\n"
     "                        [--ddf satterthwaite|kenward-roger|containment] [--name LABEL]\n"
     "                        [--relevel FACTOR=LEVEL] [--levels FACTOR=A,B,...] [--json] [--db PATH]\n"
     "                        [--adjust tukey|bonferroni|holm|sidak|none]\n\n"
     "The dissertation's Tables 21-22: per level of FACTOR the number of groups (pitchers) and\n"
     "rows (pitches) and the mean +/- SD of Y; then the mixed model Y ~ FACTOR + (1 | G) with\n"
     "emmeans and every pairwise contrast (estimate, SE, df, t, p unadjusted and Tukey-adjusted).\n"
     "Stored like a fit (kind 'compare'), the per-level rows in fit_level_summary.\n\n"
     "example: pitchlab compare --view ff_vs_cb_pitch --outcome max_ir_velocity_dps --by pitch_type --group pitcher\n", 1},
    {"curve", cmd_curve, "curve statistics over the pitch cycle: a mixed model per point, RFT and permutation thresholds",
     "usage: pitchlab curve --view V --outcome Y --formula '~ X + (1 | G)' --contrast 'A - B'\n"
     "                      [--factor X] [--perm N] [--seed S] [--jobs N] [--alpha 0.05] [--one-tailed] [--ml]\n"
     "                      [--name LABEL] [--json] [--db PATH]\n\n"
     "V has one row per trial x cycle point with trial_id and pct (pitch_cycle is one).  At every\n"
     "point the model Y ~ X + (1 | G) is fitted exactly as `pitchlab fit` fits that point's rows,\n"
     "and the contrast A - B of the factor's emmeans is tested (Satterthwaite df): its t curve\n"
     "(without a random-effects term, least squares at each point: spm1d's t tests).\n"
     "The family-wise threshold over the whole cycle is 1-D random field theory's (spm1d's rft1d)\n"
     "with the smoothness (FWHM) estimated from the conditional residual curves, two-tailed unless\n"
     "--one-tailed; --perm N adds a permutation threshold from N relabellings of the curves within\n"
     "G (between G when the factor is constant within it), refitting every point each time, on\n"
     "--jobs threads (default: every core; the result does not depend on it).\n"
     "Prints the clusters where the t curve passes the RFT threshold (start, end, extent in % of\n"
     "the cycle, p) and every point.  Stored in curve, curve_point and curve_cluster.\n\n"
     "example: pitchlab curve --view pitch_cycle --outcome gh_rotation_deg --formula '~ pitch_type + (1 | pitcher)' --contrast 'CB - FF'\n", 1},
    {"compute", cmd_compute, "compute kinematics, pitch events, pitch-cycle curves and joint/muscle moments",
     "usage: pitchlab compute [--trial ID] [--force] [--jobs N] [--model lagrange|newton|both|none] [--db PATH]\n\n"
     "For every imported trial (or trial ID): applies the session's marker map, mirrors left-handed\n"
     "pitchers, fills gaps up to max_gap frames, filters markers (filter_cutoff_hz, filter_order),\n"
     "builds segment frames and the GHJC (functional from the session's rom/model/static trial, else\n"
     "the offset), and stores joint angles, velocities and accelerations (trial_kinematics); for\n"
     "pitching trials also FC, MER, BR, MIR (trial_event) and the FC..MIR pitch cycle (cycle).  A trial\n"
     "that cannot be computed is reported with its reason and the rest compute.  Trials whose inputs\n"
     "and parameters are unchanged are skipped unless --force.  --jobs: worker threads.\n"
     "A pitch with a lead plate and the pitcher's mass, or lead knee/ankle markers, also gets OBP's\n"
     "FP10, FP100 and PKH events; one with pelvis/ankle markers or plates a trial_lower_body row.\n"
     "Then the moments (MODEL.md 4-5) of every trial with kinematics, for --model lagrange (the\n"
     "default), newton (Newton-Euler with the ball), both, or none: net, drive and muscle-element\n"
     "moments at full rate (trial_dynamics), over the pitch cycle (cycle_moment) and at the events\n"
     "(event_moment); each frame is checked against the other engine.  With them the joint loads of\n"
     "MODEL.md 4b (shoulder, elbow, wrist) and joint powers, at full rate, over the cycle (cycle_load),\n"
     "at the events (event_load), their peaks (load_peak) and the FP-BR energies (trial_load).\n"
     "--shard K/N: only the trials of the K-th of N partitions by pitcher (as import --shard).\n\n"
     "example: pitchlab compute --db study.db --model both\n", 0},
    {"export", cmd_export, "write trials as long-format CSV, or one trial as OpenSim .trc/.mot/.sto",
     "usage: pitchlab export (--trial ID | --trials ID,ID,... | --view V) --csv [--cycle] [--all-columns]\n"
     "                       [--model lagrange|newton] [--out FILE] [--db PATH]\n"
     "       pitchlab export --trial ID --format csv|trc|mot|sto [--model M] [--out FILE] [--db PATH]\n\n"
     "CSV (--csv = --format csv), one row per trial x frame: trial_id, pitcher, pitch_type, throws,\n"
     "frame (0-based), time_s, pct_cycle (FC 0, MIR 100, extended linearly outside), event (the\n"
     "events on the frame), fc_frame, mer_frame, br_frame, mir_frame (and <event>_frame of the foot\n"
     "events), then the kinematics columns\n"
     "(trunk_x_m ..., <angle>_deg, <angle>_vel_dps; clinical signs of MODEL.md 3, right-arm view) and,\n"
     "when the trial's moments are stored (--model, default lagrange), every moment column of the\n"
     "dynamics export (<coord>_net_nm, _drive_nm, _<muscle>_nm, trunk_*_net_n, muscle lengths,\n"
     "velocities and forces, then the joint loads of MODEL.md 4b: <joint>_force_<x|y|z>_n and\n"
     "<joint>_moment_<x|y|z>_nm in the distal segment's axes, <joint>_prox_... in the proximal one's,\n"
     "for shoulder, elbow, wrist, and elbow_varus_moment_nm, elbow_compressive_force_n,\n"
     "shoulder_compressive_force_n, shoulder_anterior_force_n, shoulder_internal_rotation_moment_nm).\n"
     "--cycle: one row per trial x pitch-cycle point (point, pct, mer_pct,\n"
     "br_pct, the cycle's angles in degrees, its moment curves and the model's joint loads under the\n"
     "names above).  Columns empty in every row are\n"
     "left out unless --all-columns.  --view V exports every trial of view V.  A trial of a list\n"
     "that cannot be exported is reported and left out (exit status 1).\n"
     "OpenSim, one trial: trc = markers (mm, lab frame as imported); mot = time, trunk_tx/ty/tz (m)\n"
     "and the ten angles (deg, inDegrees=yes); sto = net moments as OpenSim's Inverse Dynamics writes\n"
     "them (time, trunk_t*_force in N, <coordinate>_moment in N m, inDegrees=no).\n"
     "Standard output unless --out FILE (written whole or not at all).\n\n"
     "example: pitchlab export --view fastball_pitch --csv --cycle --out ff_cycle.csv\n", 1},
    {"report", cmd_report, "write the report: tables (Markdown, CSV, HTML) and figures (SVG, PNG, PDF)",
     "usage: pitchlab report --out DIR [--print] [--no-pdf] [--db PATH]\n\n"
     "Writes DIR/report.html (self-contained: a table of contents, numbered tables and figures,\n"
     "printable), DIR/report.pdf (printed from it by headless Chromium when installed),\n"
     "DIR/report.md, one CSV per table and DIR/figures/*.svg|png|pdf.  The report only reads the\n"
     "database: the fits behind its tables come from `pitchlab fit --plan`, and a table whose\n"
     "fit is missing names the plan step to run.  Each table is a view in reports/*.sql.\n"
     "--print also prints the tables on the terminal; --no-pdf skips the PDF.\n\n"
     "example: pitchlab report --out report\n", 1},
    {"demo", cmd_demo, "the whole pipeline on a synthetic cohort: synth, import, compute, fits, report",
     "usage: pitchlab demo --dir DIR [--full] [--db PATH]\n\n"
     "In DIR: synthesises the dissertation's design (33 pitchers, fastball and curveball, 3\n"
     "pitches each, with EMG; --full: 181 pitchers, FF CB SL CH CT, 7 pitches each), imports it\n"
     "into DIR/pitchlab.db (or --db PATH), computes kinematics and both dynamics models, runs the\n"
     "report's study plan (fit --plan), a forward simulation and the EMG comparison of 3 trials,\n"
     "writes DIR/report/ (report.html, report.pdf, report.md, CSVs, figures) and prints its main\n"
     "tables.\n\n"
     "example: pitchlab demo --dir /tmp/pitchlab-demo\n", 1},
    {"synth", cmd_synth, "write a synthetic pitching cohort: C3D files, subjects/trials CSVs, ground truth",
     "usage: pitchlab synth --out DIR [--pitchers 33] [--pitch-types FF,CB] [--pitches 3] [--seed 1]\n"
     "                      [--subject-prefix] [--emg] [--c3d-events] [--noise-mm 0.5] [--no-gaps]\n"
     "                      [--jobs N] [--design-cb-lean DEG] [--design-mer-per-lean DEG_PER_DEG]\n\n"
     "Writes a cohort of collegiate pitchers (about 15 % left-handed) into DIR: every pitch as a\n"
     "250 Hz C3D file from leg lift through follow-through (the Appendix B markers, BALL1/BALL2,\n"
     "a force plate under the lead foot, with --emg biceps/triceps/deltoid/pectoralis EMG), one\n"
     "model (range-of-motion) trial per pitcher for the functional GHJC, subjects.csv and\n"
     "trials.csv for `pitchlab import`, and the ground truth: truth/<trial>.csv (the 13\n"
     "coordinates of MODEL.md 3 and their rates per frame) and truth/trials_truth.csv (event\n"
     "frames, L1..L8, masses, GHJC per trial).  Pitch types: FF CB SL CH CT.  The same seed and\n"
     "options give the same files.  --subject-prefix labels points \"P001:RELB\"; --noise-mm sets\n"
     "the marker noise (0 for none); --no-gaps leaves out the short marker gaps; --c3d-events\n"
     "adds Foot Strike / Ball Release C3D events (else FC comes from the plate, BR from the ball).\n"
     "The full-scale cohort is --pitchers 181 --pitch-types FF,CB,SL,CH,CT --pitches 7.\n"
     "A designed effect (both 0 by default): --design-cb-lean shifts the curveball's trunk lean,\n"
     "--design-mer-per-lean adds that many deg of maximal external rotation per deg of trunk\n"
     "lean at release above 25 deg (so a fit can be checked against known coefficients).\n\n"
     "example: pitchlab synth --out cohort --pitchers 33 --pitch-types FF,CB --pitches 3 --seed 7\n", 1},
    {"simulate", cmd_simulate, "simulate a trial forward with chosen coordinates free (MODEL.md 8): r and RMS vs measured",
     "usage: pitchlab simulate --trial ID --free COORD[,COORD...] [--lock COORD,...] [--mass-lb LB | --mass-kg KG]\n"
     "                         [--switch 'COORD>VALUE:MUSCLE.PROP OP VALUE']... [--rtol R] [--atol A]\n"
     "                         [--stepper rk8pd|rkf45|rkck|msadams] [--max-steps N] [--muscle-set NAME]\n"
     "                         [--q0 COORD=VALUE,...] [--qdot0 COORD=VALUE,...] [--frames FROM:TO]\n"
     "                         [--json] [--db PATH]\n\n"
     "Integrates the arm (GSL adaptive ODE driver) from the trial's first frame in range (its stored\n"
     "angles and velocities, or values given with --q0 elbow_flexion=0.55rad and --qdot0\n"
     "elbow_flexion=0dps, e.g. a start at rest): the --free coordinates move under gravity, inertia\n"
     "and the muscle elements, --lock ones stay at their initial value, every other one follows the\n"
     "measured kinematics (natural cubic spline).  A hand-held load is a point mass at the hand's end.\n"
     "--switch gives a muscle new constants once a coordinate passes a threshold (rad, or with deg),\n"
     "e.g. 'elbow_flexion>2.3:biceps.stiffness*=2'.\n"
     "Frames: --frames FROM:TO (TO exclusive), default the pitch cycle FC..MIR (whole trial without\n"
     "events).  Tolerances default to model_param sim_rtol, sim_atol.  Prints Pearson r and RMS error\n"
     "of each free coordinate against the measurement (Tables 14, 16) and stores the run (simulation,\n"
     "simulation_coord); a diverging run is reported and not stored.\n\n"
     "example: pitchlab simulate --trial 3 --free elbow_flexion --mass-lb 10\n", 1},
    {"calibrate", cmd_calibrate, "fit muscle constants K1, K2, mu to measured motion or EMG moments; store a named set",
     "usage: pitchlab calibrate --trial ID --name SET [--muscles biceps,triceps] [--fields k1,mu]\n"
     "                          [--target motion|emg] [--free COORD,...] [--switch SWITCH]...\n"
     "                          [--map muscle=CHANNEL,...] [--mvc-trial ID] [--window N]\n"
     "                          [--bound-factor 100] [--max-iter 100] [--muscle-set START]\n"
     "                          [--frames FROM:TO] [--rtol R] [--atol A] [--db PATH]\n\n"
     "Bounded nonlinear least squares (gsl_multifit_nlinear): each constant starts at the START set's\n"
     "value (default model_param muscle_set) and stays within [start / f, start x f].  --target motion\n"
     "(default) fits the simulation of the --free coordinates (default elbow_flexion) to the measured\n"
     "angles; --target emg fits the model's muscle moments to the EMG-based ones (see pitchlab emg).\n"
     "--fields defaults to k1,mu: K1 and K2 share the rest length by default, so only their sum shows\n"
     "in the data.  With --switch (simulate's syntax) the switched law of each fitted muscle is\n"
     "fitted too (the dissertation's biceps/triceps constants past 2.3 rad) and stored as its phase;\n"
     "simulate --muscle-set SET applies those switches.  Stores the set (muscle_param_set,\n"
     "muscle_param_value) with standard errors and residuals; a fit that does not converge is\n"
     "reported and nothing is stored.  `pitchlab param set muscle_set SET` makes compute use the\n"
     "set's base constants.\n\n"
     "example: pitchlab calibrate --trial 3 --muscles biceps,triceps --target motion --name elbow_fit\n", 1},
    {"emg", cmd_emg, "EMG envelopes to Marras muscle moments, Pearson r against the model's muscle moments",
     "usage: pitchlab emg --trial ID [--map muscle=CHANNEL,...] [--mvc-trial ID] [--window N] [--gain G]\n"
     "                    [--muscle-set NAME] [--frames FROM:TO] [--json] [--db PATH]\n\n"
     "For each mapped muscle (default map: model_param emg_channel_<muscle>, the synth labels Biceps,\n"
     "Triceps, Deltoid, PecMajor): rectify the analog channel, moving RMS over --window samples\n"
     "(default model_param emg_rms_window, 30), average to the point rate, normalise by the envelope\n"
     "maximum of the --mvc-trial (default the trial itself), and form the Marras moment (gain default\n"
     "model_param emg_marras_gain_n_per_cm2) on the muscle's main coordinate.  Prints Pearson r against\n"
     "the model's muscle moment there (Tables 15, 17, 19) and stores it (emg_result).\n\n"
     "example: pitchlab emg --trial 3 --map 'biceps=Biceps,triceps=Triceps' --window 30\n", 1},
    {"whatif", cmd_whatif, "re-run a trial's inverse dynamics with changed inputs: baseline vs changed peak moments",
     "usage: pitchlab whatif --trial ID --set CHANGE [--set CHANGE]... [--json] [--save NAME]\n"
     "                       [--muscle-set NAME] [--db PATH]\n\n"
     "CHANGE is NAME+=VALUEunit, -=, *= (a bare factor) or =, applied in order: NAME a coordinate\n"
     "(trunk_lean+=10deg, gh_abduction-=15deg), a coordinate's velocity (gh_rotation_velocity+=500dps),\n"
     "body_mass (+=10kg, *=1.1) or a muscle property (infraspinatus.stiffness*=2, biceps.damping*=0.5,\n"
     "triceps.rest_length+=2cm).  An angle change is applied in full from foot contact to maximal\n"
     "internal rotation, ramped in and out by a quintic smoothstep over model_param whatif_ramp_s, and its\n"
     "velocity and acceleration are the exact derivatives of the changed angle.  Prints, for every\n"
     "coordinate, the peak (signed value of largest magnitude over FC..MIR) of the net, drive and each\n"
     "spanning muscle's moment before and after (Tables 26-30).  --json: {\"trial\", \"changes\",\n"
     "\"peaks\": [{\"quantity\": \"<coord>_<component>\", \"baseline\", \"changed\"}]}.  The stored trial\n"
     "never changes; --save stores the comparison as a named scenario (whatif_scenario, whatif_peak).\n\n"
     "example: pitchlab whatif --trial 3 --set 'trunk_lean+=10deg' --set 'body_mass+=10kg'\n", 1},
    {"check", cmd_check, "check the database: SQLite's integrity_check, pitchlab's invariants, import warnings and errors",
     "usage: pitchlab check [--db PATH]\n\n"
     "Opens the database read-only and runs PRAGMA integrity_check, then the invariants of\n"
     "sql/queries/check_invariants.sql: every trial's markers and analog channels are stored,\n"
     "BLOB lengths equal frames x record size (markers, channels, kinematics, moments), results\n"
     "are newer than the trials they came from.  Exits 1 naming the first problem; on a sound\n"
     "database lists the trials whose C3D files had warnings that lose nothing, and those\n"
     "imported damaged (--accept-damaged) with what was lost, then the inputs imports refused\n"
     "(table import_error) by category: damaged, format, io, metadata, csv, duplicate, each\n"
     "with its count and latest five, and exits 0.\n\n"
     "example: pitchlab check --db study.db\n", 0},
    {"merge", cmd_merge, "combine shard databases (import/compute --shard K/N) into one",
     "usage: pitchlab merge SHARD.db... --into TARGET.db\n\n"
     "Copies every row of each shard into TARGET (created when missing), table by table in\n"
     "foreign-key order, with new ids where the target's are taken and every reference rewritten.\n"
     "A row already in the target (same natural key: pitcher code, trial path, ...) and equal in\n"
     "every column is not copied again, so merging twice changes nothing; one that differs is a\n"
     "conflict, reported with the table, key and column, and nothing of that shard is kept.  The\n"
     "fit tables are not merged: run the fits (or `fit --plan`) on the merged database.  Each shard\n"
     "must be at this pitchlab's schema version.\n\n"
     "example: pitchlab merge shard-1.db shard-2.db shard-3.db shard-4.db --into season.db\n", 1},
    {NULL, NULL, NULL, NULL, 0},
};

/* GSL's default handler aborts; pitchlab checks GSL's return codes instead (GSL manual,
 * "Error handling"), so the handler is switched off once at start-up. */
static void install_gsl_handler(void) { gsl_set_error_handler_off(); }

int main(int argc, char **argv)
{
    install_gsl_handler();
    /* A file-size limit (ulimit -f) would kill the process on the write that crosses it;
     * ignored, the write fails with EFBIG and is reported per file, as a full disk is. */
    signal(SIGXFSZ, SIG_IGN);
#ifdef __GLIBC__
    /* Large trials' sample arrays (4 MiB and up) are mapped and unmapped one by one, so
     * memory freed after a trial is stored goes back to the system: glibc's adaptive
     * threshold would otherwise move them into the heap, where an import of many large files
     * kept growing (README, "Memory").  Smaller arrays (a typical 250 Hz pitch: 0.1-2 MB)
     * stay in the heap, and the heap keeps up to 64 MiB free at its top: mapping, zeroing
     * and unmapping them for every trial, and trimming the heap after each, cost a quarter
     * of the dynamics' CPU time in page faults and TLB flushes (README, "Speed"). */
    mallopt(M_MMAP_THRESHOLD, 4 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 64 * 1024 * 1024);
#endif
    pl_err err;
    pl_clear(&err);
    cmd_cli_ctx ctx = {.out = stdout, .msg = stderr};

    if (argc < 2) {
        cmd_help(&ctx, 1, argv, &err);
        return 2;
    }
    const char *db_opt = NULL;
    if (cmd_cli_take_value(&argc, argv, "--db", &db_opt, &err) < 0) {
        fprintf(stderr, "pitchlab: %s\n", err.msg);
        return 2;
    }
    if (argc < 2) {
        cmd_help(&ctx, 1, argv, &err);
        return 2;
    }
    ctx.db_path = db_opt;
    int sub_argc = argc - 1;
    char **sub_argv = argv + 1;

    if (strcmp(sub_argv[0], "--help") == 0 || strcmp(sub_argv[0], "-h") == 0)
        sub_argv[0] = "help";
    if (strcmp(sub_argv[0], "--version") == 0) {
        printf("pitchlab %s\n", pitchlab_version());
        return 0;
    }
    const struct cmd_cli_command *cmd = cmd_cli_find(sub_argv[0]);
    if (!cmd) {
        fprintf(stderr, "pitchlab: no command %s (see: pitchlab help)\n", sub_argv[0]);
        return 2;
    }
    /* A command given fewer arguments than it needs prints its usage (with an example). */
    if (sub_argc - 1 < cmd->min_args) {
        fputs(cmd->usage, stdout);
        return 2;
    }
    int rc = cmd->handler(&ctx, sub_argc, sub_argv, &err);
    fflush(ctx.out);
    if (rc != PL_OK && err.msg[0])
        fprintf(stderr, "pitchlab: %s\n", err.msg);
    else if (rc != PL_OK && rc != PL_EPARTIAL)
        fprintf(stderr, "pitchlab: %s\n", pl_strerror(rc));
    return pl_exit_status(rc);
}
