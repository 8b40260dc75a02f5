-- 017_body_com.sql - the lead knee, the whole-body centre of gravity and the trunk's
-- counter-rotation of a pitch (src/kin/com.h defines them; sql/poi_lower_body.sql presents them
-- under Driveline OpenBiomechanics' column names): the model constants they need, with their
-- sources, and their columns in trial_lower_body (008_lower_body.sql).
--
-- Applied once by db.c when PRAGMA user_version < 17.
--
-- New trial_lower_body columns (SI units, the right-arm view; NULL where the markers a value
-- needs are absent: the knee needs LASI RASI LPSI RPSI LTHI LKNE LTIB LANK, the centre of mass
-- in addition the head, trunk, both arms and both legs and feet of the Appendix B set):
--   lead_knee_flexion_fp, lead_knee_flexion_br  lead knee flexion (rad, 0 straight, + flexed)
--                        at fp_frame and at BR: the angle between thigh (Harrington hip centre
--                        to the chord knee centre) and shank (knee centre to the chord ankle
--                        centre) about the knee's axis (kin_com_knee_flexion).
--   lead_knee_extension_velocity_fp_rps, _br_rps  minus its rate (central differences), rad/s,
--                        at fp_frame and BR; lead_knee_extension_velocity_max_rps its largest
--                        value from fp_frame to MIR.
--   lead_knee_extension_fp_br  lead_knee_flexion_fp - lead_knee_flexion_br (rad, + extended).
--   cog_velocity_max_mps the largest velocity of the whole-body centre of mass (de Leva's 14
--                        segments) along the horizontal throw direction, from the first frame to
--                        BR (m/s); cog_velocity_pkh_mps that velocity at PKH (NULL without PKH).
--   torso_rotation_min   the smallest trunk rotation (MODEL.md 3, rad; the counter-rotation of
--                        the wind-up) from the first frame to fp_frame.
--   lead_hip_flexion_fp, lead_hip_abduction_fp, lead_hip_internal_rotation_fp, the same at _br,
--   and rear_hip_..._fp, _br  the hip angles (rad) of the lead (glove-side) and rear thigh in the
--                        pelvis at fp_frame and BR: the thigh frame (origin HJC, z toward the hip
--                        from the chord knee centre, y the knee's axis) in the pelvis frame by a
--                        Cardan Y-X-Z sequence with clinical signs, flexion, abduction and internal
--                        rotation + (kin_com_hip).
ALTER TABLE trial_lower_body ADD COLUMN lead_knee_flexion_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_knee_flexion_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_knee_extension_velocity_fp_rps REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_knee_extension_velocity_br_rps REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_knee_extension_velocity_max_rps REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_knee_extension_fp_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN cog_velocity_max_mps REAL;
ALTER TABLE trial_lower_body ADD COLUMN cog_velocity_pkh_mps REAL;
ALTER TABLE trial_lower_body ADD COLUMN torso_rotation_min REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_hip_flexion_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_hip_abduction_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_hip_internal_rotation_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_hip_flexion_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_hip_abduction_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN lead_hip_internal_rotation_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN rear_hip_flexion_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN rear_hip_abduction_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN rear_hip_internal_rotation_fp REAL;
ALTER TABLE trial_lower_body ADD COLUMN rear_hip_flexion_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN rear_hip_abduction_br REAL;
ALTER TABLE trial_lower_body ADD COLUMN rear_hip_internal_rotation_br REAL;

-- Hip joint centre: Harrington et al. 2007's regression on pelvis width PW (|LASI - RASI|)
-- and depth PD (mid-ASIS to mid-PSIS) alone, in the pelvis frame of src/kin/lower.h (origin
-- mid-ASIS, x anterior, y left, z superior).  Harrington's leg-length form needs a measured
-- leg length, which pitchlab's anthropometrics do not carry.
-- Knee and ankle joint centres: Plug-in Gait's chord construction, whose offset is half the
-- joint's measured width plus the marker's radius; pitchlab has no knee or ankle width
-- measurement, so the offsets are defaults for an adult (about 0.10 m knee and 0.07 m ankle
-- width, 14 mm markers).  The glove arm's shoulder centre reuses ghjc_offset_factor
-- (MODEL.md 2's offset rule), from LSHO and LELB.
-- Segments of the centre of mass: de Leva 1996 Table 4, male: the mass fractions of the head,
-- thighs, shanks and feet beside those of 002 (trunk, arm segments), and each segment's
-- centre-of-mass position as a fraction of its length from its proximal end point: the trunk
-- from the suprasternale (the CLAV marker) to the mid-hip point (Table 4's second trunk row;
-- its first row measures 0.5138 from the cervicale instead), the upper arm from the shoulder
-- to the elbow joint centre, the forearm from the elbow to the wrist joint centre, the hand
-- from the wrist joint centre to the third metacarpale (the FIN marker), the thigh from the
-- hip to the knee joint centre, the shank from the knee joint centre to the lateral malleolus
-- (the ANK marker), the foot from the heel to the toe tip (the HEE and TOE markers).  The
-- head's centre is the centroid of its four markers (de Leva measures it from the vertex,
-- which the markers do not give).
INSERT INTO model_param (name, value, text_value, unit, source, description) VALUES
('hjc_harrington_ap_pd',   -0.24,   NULL, '1', 'Harrington, Zavatsky, Lawson, Yuan, Theologis 2007, J Biomech 40:595, regression on PW and PD', 'hip joint centre, anterior coordinate in the pelvis frame: this x pelvis depth + hjc_harrington_ap_0_m'),
('hjc_harrington_ap_0_m',  -0.0099, NULL, 'm', 'Harrington et al. 2007 (-9.9 mm)', 'hip joint centre, anterior coordinate: constant term'),
('hjc_harrington_sup_pw',  -0.30,   NULL, '1', 'Harrington et al. 2007, regression on PW', 'hip joint centre, superior coordinate: this x pelvis width + hjc_harrington_sup_0_m'),
('hjc_harrington_sup_0_m', -0.0109, NULL, 'm', 'Harrington et al. 2007 (-10.9 mm)', 'hip joint centre, superior coordinate: constant term'),
('hjc_harrington_lat_pw',   0.33,   NULL, '1', 'Harrington et al. 2007, regression on PW', 'hip joint centre, lateral distance from the mid-ASIS plane: this x pelvis width + hjc_harrington_lat_0_m'),
('hjc_harrington_lat_0_m',  0.0073, NULL, 'm', 'Harrington et al. 2007 (7.3 mm)', 'hip joint centre, lateral distance: constant term'),
('knee_marker_offset_m',    0.057,  NULL, 'm', 'Vicon Plug-in Gait chord rule, (knee width + marker diameter) / 2 for a 0.10 m knee and 14 mm markers (pitchlab default: no knee width is measured)', 'knee joint centre medial of the KNE marker'),
('ankle_marker_offset_m',   0.042,  NULL, 'm', 'Vicon Plug-in Gait chord rule, (ankle width + marker diameter) / 2 for a 0.07 m ankle and 14 mm markers (pitchlab default: no ankle width is measured)', 'ankle joint centre medial of the ANK marker'),
('mass_fraction_head_deleva',  0.0694, NULL, '1', 'de Leva 1996, J Biomech 29:1223, Table 4 (male)', 'head and neck mass / body mass'),
('mass_fraction_thigh_deleva', 0.1416, NULL, '1', 'de Leva 1996, Table 4 (male)', 'thigh mass / body mass'),
('mass_fraction_shank_deleva', 0.0433, NULL, '1', 'de Leva 1996, Table 4 (male)', 'shank mass / body mass'),
('mass_fraction_foot_deleva',  0.0137, NULL, '1', 'de Leva 1996, Table 4 (male)', 'foot mass / body mass'),
('com_fraction_trunk_deleva',     0.4486, NULL, '1', 'de Leva 1996, Table 4 (male), trunk from the suprasternale to the mid-hip point', 'trunk centre of mass from CLAV toward the midpoint of the hip joint centres'),
('com_fraction_upper_arm_deleva', 0.5772, NULL, '1', 'de Leva 1996, Table 4 (male), shoulder to elbow joint centre', 'upper-arm centre of mass from the shoulder centre'),
('com_fraction_forearm_deleva',   0.4574, NULL, '1', 'de Leva 1996, Table 4 (male), elbow to wrist joint centre', 'forearm centre of mass from the elbow centre'),
('com_fraction_hand_deleva',      0.7900, NULL, '1', 'de Leva 1996, Table 4 (male), wrist joint centre to the third metacarpale', 'hand centre of mass from the wrist centre toward FIN'),
('com_fraction_thigh_deleva',     0.4095, NULL, '1', 'de Leva 1996, Table 4 (male), hip to knee joint centre', 'thigh centre of mass from the hip centre'),
('com_fraction_shank_deleva',     0.4459, NULL, '1', 'de Leva 1996, Table 4 (male), knee joint centre to the lateral malleolus', 'shank centre of mass from the knee centre toward ANK'),
('com_fraction_foot_deleva',      0.4415, NULL, '1', 'de Leva 1996, Table 4 (male), heel to toe tip', 'foot centre of mass from HEE toward TOE');
