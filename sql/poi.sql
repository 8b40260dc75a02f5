-- poi.sql - Driveline OpenBiomechanics' (OBP) point-of-interest metrics of the throwing arm and
-- trunk, one row per pitch, under OBP's column names and in OBP's units (poi_metrics.csv of
-- github.com/drivelineresearch/openbiomechanics, baseball_pitching/data/poi), from what
-- pitchlab's model computes (MODEL.md 3, 4b, 7).  The lower body (stride, pelvis, hip-shoulder
-- separation, ground reaction forces, the lead knee, the centre of gravity) and the trunk's
-- counter-rotation (torso_rotation_min) are the view poi_lower_body, joined on trial_id.
-- Re-created by db.c whenever this file changes.
--
-- How pitchlab's numbers differ from OBP's, for every column (read before comparing):
--   - OBP's numbers come from a Visual3D model with its own segment frames and joint centres,
--     its signals filtered at 20 Hz (OBP's README); pitchlab's from MODEL.md's (markers filtered
--     at 15 Hz, the frames of MODEL.md 2, a functional or offset GHJC at its trial mean in T).
--   - Shoulder angles: OBP resolves the humerus in the thorax by an Euler Z-Y-Z sequence
--     (plane of elevation, elevation, axial rotation), then shifts and negates components to
--     "coach intuition"; pitchlab uses MODEL.md 3's Cardan X-Y-Z (abduction, horizontal
--     abduction, axial rotation last).  Near 90 deg of abduction, where pitchers throw, the two
--     give close abduction and rotation; horizontal abduction is pitchlab's (0 = the arm in the
--     trunk's frontal plane, + behind it), whose zero can sit some degrees from OBP's.
--   - Torso angles: pitchlab's trunk tilt, lean and rotation are Cardan Y-X-Z angles of the
--     trunk in the throw's heading frame (MODEL.md 3); OBP's are the thorax in the lab.  Tilt
--     and lean are therefore about the throw's axes, not the trunk's own: at foot plant, with
--     the trunk side-on, "anterior tilt" is a bend toward home plate.  Rotation keeps MODEL.md
--     3's zero, the chest facing the throw (as poi_lower_body's pelvis rotation does); OBP's
--     torso_rotation is 0 side-on (about 0 at foot plant, 110-140 at release), about 90 deg
--     above pitchlab's.
--   - Elbow pronation is MODEL.md's wrist long-axis angle (pronation +, 0 palm forward), as
--     OBP's elbow_pronation ("wrist pronation angle").
--   - Loads and energies are the 'newton' model's (Newton-Euler with the ball while held,
--     MODEL.md 4 and 4b), NULL until `pitchlab compute --model newton` (or both) has run.
--     OBP's are Visual3D's inverse dynamics with its segment parameters; pitchlab's segments
--     are MODEL.md 4's cylinders with Clauser's fractions.
--   - fp (foot plant): the lead plate's first frame at 100 % body weight (trial_event FP100,
--     OBP's definition) when the kinematics found it, else MODEL.md 7's foot contact (FC, the
--     plate's 20 N threshold or the foot markers); fp_event says which.
--   - Windows: peaks are over the pitch cycle, FC to MIR (MODEL.md 7); OBP takes some over the
--     whole trial.
--   - Degrees: 180 / pi = 57.29577951308232.
--
-- poi: one row per pitching trial whose four events were found (trial_kinematics
-- events_status 'ok').
--   trial_id, p_throws (the real hand, R/L; every angle and load is in the right-arm view, so a
--     left-hander's signs match a right-hander's), pitch_type, pitch_speed_mph, fp_event
--   max_shoulder_internal_rotational_velo  deg/s: peak GH internal-rotation velocity (axial
--     angle rate, internal +), FC..MIR at full rate (trial_kinematics); OBP: the shoulder's
--     Euler rate.
--   max_elbow_extension_velo  deg/s: peak elbow extension velocity (minus the flexion rate),
--     FC..MIR at full rate.
--   max_torso_rotational_velo  deg/s: peak trunk rotation (Cardan Z) rate over the 101-point
--     cycle (cycle table: FC..MIR); OBP: the thorax's axial angular velocity.
--   max_elbow_flexion  deg: largest elbow flexion over the cycle (FC..MIR).
--   max_shoulder_external_rotation  deg, positive: maximal external rotation, minus the GH
--     axial angle at MER (MER is its minimum from FC to BR).
--   max_shoulder_horizontal_abduction  deg: largest GH horizontal abduction over the cycle.
--   shoulder_abduction_<e>, shoulder_horizontal_abduction_<e>, shoulder_external_rotation_<e>
--     (minus the axial angle), elbow_flexion_<e>, elbow_pronation_<e>, torso_anterior_tilt_<e>
--     (trunk tilt, anterior +), torso_lateral_tilt_<e> (trunk lean, + toward the glove side:
--     OBP's "glove side +"), torso_rotation_<e> (rotation toward the throw +, 0 facing it) at
--     e = fp, mer, br: the full-rate values at the event's frame (trial_event), degrees.  OBP
--     publishes the fp set, elbow_flexion_mer and the torso angles at mer and br; the other
--     event columns follow its naming.
--   elbow_varus_moment  N m: peak elbow varus moment, max of elbow_moment_x_nm (MODEL.md 4b:
--     the upper arm's moment on the forearm about x_f, varus +) over FC..MIR at full rate.
--   shoulder_internal_rotation_moment  N m: peak shoulder internal-rotation moment, max of
--     shoulder_moment_z_nm (about the humerus's long axis, internal +) over FC..MIR.
--   arm_slot  deg: at BR, the forearm's (elbow to wrist) elevation above the horizontal in the
--     plane normal to the throw (90 overhand, 0 level sidearm); OBP: "global forearm
--     projection angle".
--   shoulder_transfer_fp_br, shoulder_generation_fp_br, shoulder_absorption_fp_br,
--   elbow_transfer_fp_br, elbow_generation_fp_br, elbow_absorption_fp_br  J, fp to BR
--     (Robertson & Winter 1980; trial_load, schema/007_loads.sql; 'newton' model), with F, M
--     the proximal segment's force and moment on the distal chain at the joint centre and v
--     that centre's velocity: generation and absorption = the integrals of the positive and
--     (as a positive number) negative parts of the joint moment power M . (w_distal -
--     w_proximal); transfer = the integral of F . v + M . w_proximal (what the proximal
--     segment gave up across the joint) less the absorption: the energy that passed through
--     neither generated nor absorbed.  The distal chain received transfer + generation.
--   thorax_distal_transfer_fp_br  J: what the trunk gave up across the shoulder, the integral
--     of F . v + M . w_trunk = shoulder transfer + absorption.  OBP's published rows satisfy
--     thorax_distal_transfer_fp_br - shoulder_transfer_fp_br = shoulder_absorption_fp_br
--     (exactly in most), which is how these definitions were matched to OBP's; OBP computes
--     its powers in Visual3D from its own segments, so the values still differ.
DROP VIEW IF EXISTS poi;
CREATE VIEW poi AS
WITH fp AS (
    SELECT e.*, 'FP100' AS fp_event FROM trial_event e WHERE e.event = 'FP100' AND e.trunk_tilt IS NOT NULL
    UNION ALL
    SELECT e.*, 'FC' AS fp_event FROM trial_event e WHERE e.event = 'FC'
      AND NOT EXISTS (SELECT 1 FROM trial_event x WHERE x.trial_id = e.trial_id AND x.event = 'FP100'
                      AND x.trunk_tilt IS NOT NULL)
),
cyc AS (
    SELECT c.trial_id, max(c.trunk_rotation_vel) AS torso_vel, max(c.elbow_flexion) AS elbow_flex,
           max(c.gh_horizontal_abduction) AS habd
    FROM cycle c GROUP BY c.trial_id
)
SELECT k.trial_id, p.throws AS p_throws, t.pitch_type, t.ball_speed_mps / 0.44704 AS pitch_speed_mph,
       fp.fp_event,
       k.peak_ir_velocity_rps * 57.29577951308232 AS max_shoulder_internal_rotational_velo,
       k.peak_elbow_extension_velocity_rps * 57.29577951308232 AS max_elbow_extension_velo,
       cyc.torso_vel * 57.29577951308232 AS max_torso_rotational_velo,
       cyc.elbow_flex * 57.29577951308232 AS max_elbow_flexion,
       -mer.gh_rotation * 57.29577951308232 AS max_shoulder_external_rotation,
       cyc.habd * 57.29577951308232 AS max_shoulder_horizontal_abduction,
       fp.gh_abduction * 57.29577951308232 AS shoulder_abduction_fp,
       fp.gh_horizontal_abduction * 57.29577951308232 AS shoulder_horizontal_abduction_fp,
       -fp.gh_rotation * 57.29577951308232 AS shoulder_external_rotation_fp,
       fp.elbow_flexion * 57.29577951308232 AS elbow_flexion_fp,
       fp.wrist_pronation * 57.29577951308232 AS elbow_pronation_fp,
       fp.trunk_tilt * 57.29577951308232 AS torso_anterior_tilt_fp,
       fp.trunk_lean * 57.29577951308232 AS torso_lateral_tilt_fp,
       fp.trunk_rotation * 57.29577951308232 AS torso_rotation_fp,
       mer.gh_abduction * 57.29577951308232 AS shoulder_abduction_mer,
       mer.gh_horizontal_abduction * 57.29577951308232 AS shoulder_horizontal_abduction_mer,
       -mer.gh_rotation * 57.29577951308232 AS shoulder_external_rotation_mer,
       mer.elbow_flexion * 57.29577951308232 AS elbow_flexion_mer,
       mer.wrist_pronation * 57.29577951308232 AS elbow_pronation_mer,
       mer.trunk_tilt * 57.29577951308232 AS torso_anterior_tilt_mer,
       mer.trunk_lean * 57.29577951308232 AS torso_lateral_tilt_mer,
       mer.trunk_rotation * 57.29577951308232 AS torso_rotation_mer,
       br.gh_abduction * 57.29577951308232 AS shoulder_abduction_br,
       br.gh_horizontal_abduction * 57.29577951308232 AS shoulder_horizontal_abduction_br,
       -br.gh_rotation * 57.29577951308232 AS shoulder_external_rotation_br,
       br.elbow_flexion * 57.29577951308232 AS elbow_flexion_br,
       br.wrist_pronation * 57.29577951308232 AS elbow_pronation_br,
       br.trunk_tilt * 57.29577951308232 AS torso_anterior_tilt_br,
       br.trunk_lean * 57.29577951308232 AS torso_lateral_tilt_br,
       br.trunk_rotation * 57.29577951308232 AS torso_rotation_br,
       lv.max_value AS elbow_varus_moment,
       lir.max_value AS shoulder_internal_rotation_moment,
       tl.arm_slot_deg AS arm_slot,
       tl.shoulder_transfer_j AS shoulder_transfer_fp_br,
       tl.shoulder_generation_j AS shoulder_generation_fp_br,
       tl.shoulder_absorption_j AS shoulder_absorption_fp_br,
       tl.elbow_transfer_j AS elbow_transfer_fp_br,
       tl.elbow_generation_j AS elbow_generation_fp_br,
       tl.elbow_absorption_j AS elbow_absorption_fp_br,
       tl.shoulder_transfer_j + tl.shoulder_absorption_j AS thorax_distal_transfer_fp_br
FROM trial_kinematics k
JOIN trial t ON t.id = k.trial_id
LEFT JOIN session s ON s.id = t.session_id
LEFT JOIN pitcher p ON p.id = s.pitcher_id
LEFT JOIN fp ON fp.trial_id = k.trial_id
JOIN trial_event mer ON mer.trial_id = k.trial_id AND mer.event = 'MER'
JOIN trial_event br ON br.trial_id = k.trial_id AND br.event = 'BR'
LEFT JOIN cyc ON cyc.trial_id = k.trial_id
LEFT JOIN load_peak lv ON lv.trial_id = k.trial_id AND lv.model = 'newton' AND lv.component = 'elbow_moment_x_nm'
LEFT JOIN load_peak lir ON lir.trial_id = k.trial_id AND lir.model = 'newton' AND lir.component = 'shoulder_moment_z_nm'
LEFT JOIN trial_load tl ON tl.trial_id = k.trial_id AND tl.model = 'newton'
WHERE k.status = 'ok' AND k.events_status = 'ok' AND t.kind = 'pitch';
