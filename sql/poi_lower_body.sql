-- poi_lower_body.sql - the lower-body columns of Driveline's OpenBiomechanics (OBP)
-- point-of-interest table (baseball_pitching/data/poi/poi_metrics.csv in
-- drivelineresearch/openbiomechanics), one row per pitching trial whose four MODEL.md 7
-- events were found and which carries lower-body markers (LASI RASI LPSI RPSI, LANK RANK)
-- or force plates.  The arm and trunk columns are in the `poi` view; both carry trial_id.
-- Read from trial_lower_body (008_lower_body.sql), which src/kin/lower.h and
-- src/kin/events.h define.  Re-created by db.c whenever the text of sql/*.sql changes.
--
-- Units are OBP's: degrees, N, N/s, and stride length in % of body height.  A left-hander
-- is reported in the mirrored right-arm view (MODEL.md 1), which is OBP's "righty/lefty
-- symmetry" as well.  Where OBP's model (Visual3D, a hybrid inverse-kinematics model on its
-- own marker set, 20 Hz kinematic and 40 Hz force filters) differs, the column says how.
-- Foot plant ("_fp") is FP100, the first frame at which the lead plate carries 100 % of body
-- weight, as OBP; without a lead plate or the pitcher's mass it falls back to MODEL.md 7's
-- FC (fp_event says which one a row used).  Without the markers or plate a column needs,
-- it is NULL.
--
--   trial_id
--   fp_event                   'FP100' or 'FC': the frame the _fp columns are read at
--                              (pitchlab's, not an OBP column).
--   stride_length              lead ankle marker minus rear ankle marker at foot plant, its
--                              horizontal part along the throw direction, in % of the
--                              pitcher's measured height.  OBP's README calls the column
--                              "% body height" while its poi_metrics.csv holds fractions
--                              (0.84 for 84 %): divide by 100 to compare with that file.
--                              OBP measures between its model's ankle joint centres; the
--                              markers' midpoint offset cancels only when both feet are
--                              placed alike.
--   stride_angle               direction of that step from the throw direction in the
--                              horizontal plane, deg, + toward the throwing-arm side
--                              (cross-body), as OBP.
--   pelvis_anterior_tilt_fp, pelvis_lateral_tilt_fp, pelvis_rotation_fp
--                              the pelvis frame of the four pelvis markers (kin/lower.h) in
--                              the lab, with the trunk's Cardan sequence Y-X-Z and signs
--                              (MODEL.md 3): anterior tilt +, lateral tilt + when the
--                              throwing-side hip is above the glove-side one (OBP's
--                              "throwing side hip hike" +), rotation + toward the throw, deg,
--                              at foot plant.  OBP's pelvis is Visual3D's CODA pelvis with
--                              its own sequence; pitchlab's rotation is zero when the pelvis
--                              faces the throw, OBP's when it is side-on to it, so OBP's
--                              pelvis_rotation_fp is about pitchlab's + 90 deg.
--   rotation_hip_shoulder_separation_fp, max_rotation_hip_shoulder_separation
--                              pelvis rotation minus trunk rotation (MODEL.md 3's trunk
--                              frame), deg, + when the pelvis is turned further toward the
--                              throw: at foot plant, and its maximum from FC to BR
--                              inclusive.  OBP takes the Z angle of its torso-pelvis joint
--                              (torso in pelvis), which equals this difference when both
--                              segments are upright and differs by their tilt and lean
--                              otherwise.
--   lead_grf_x_max, lead_grf_y_max, lead_grf_z_max, lead_grf_mag_max
--                              peaks of the ground reaction force on the lead foot, N, lab
--                              frame, after the plate's channels are combined and calibrated
--                              by its C3D FORCE_PLATFORM:TYPE (1-4) and turned into the lab
--                              by its corners (kin/lower.h), low-passed at
--                              grf_filter_cutoff_hz (default 40 Hz, as OBP): x braking
--                              (against the throw), y toward the lead foot's lateral (glove)
--                              side, z vertical, and the resultant; over the whole trial.
--   rear_grf_x_max, rear_grf_y_max, rear_grf_z_max, rear_grf_mag_max
--                              the same on the rear foot's plate: x push-off (toward the
--                              throw), y toward the rear foot's lateral (throwing-arm) side.
--                              OBP's files give no sign rule for y beyond "lateral"; this is
--                              pitchlab's reading of it.
--   peak_rfd_lead, peak_rfd_rear
--                              the largest rate of rise of the resultant ground reaction
--                              force of each foot (central differences of the filtered
--                              force at the analog rate), N/s over the whole trial.  OBP's
--                              README gives N/s, but its published values (about 2-180) fit
--                              body weights per second better; compare with care.
--   lead_grf_angle_at_max, rear_grf_angle_at_max
--                              the resultant's elevation above the horizontal, deg, in the
--                              vertical plane of the throw from the braking (lead) or push-off
--                              (rear) direction, at the sample where the resultant peaks
--                              (OBP's "projection angle"; its figure measures it the same way,
--                              its values lie around 50-65 deg).
--   max_pelvis_rotational_velo  largest pelvis rotation velocity toward the throw, deg/s,
--                              from the trial's first frame to MIR (central differences of
--                              the unwrapped pelvis rotation; OBP differentiates its own
--                              filtered pelvis angle).
--   timing_peak_torso_to_peak_pelvis_rot_velo  time from that peak to the trunk's peak
--                              rotation velocity (MODEL.md 3 trunk_rotation) in the same window,
--                              s, + when the trunk peaks later.
-- The lead knee (src/kin/com.h; needs LASI RASI LPSI RPSI LTHI LKNE LTIB LANK): the hip joint
-- centre by Harrington et al.'s (2007) regression on pelvis width and depth, the knee and ankle
-- joint centres by Plug-in Gait's chord rule (offsets knee_marker_offset_m, ankle_marker_offset_m:
-- defaults, as no knee or ankle width is measured), knee flexion the angle between thigh (hip to
-- knee centre) and shank (knee to ankle centre) about the knee's axis, 0 straight, + flexed.
-- OBP's knee is Visual3D's joint angle between its own thigh and shank segments (a hybrid
-- model on medial and lateral knee and ankle markers, RMKNE LMKNE); pitchlab's uses the lateral
-- markers and the chord, as Plug-in Gait does, so its zero can sit a few degrees from OBP's.
--   lead_knee_flexion_fp, lead_knee_flexion_br  lead knee flexion at foot plant and at BR, deg
--                              (pitchlab's, not OBP columns: what the next two are made of).
--   lead_knee_extension_angular_velo_fp, lead_knee_extension_angular_velo_br  lead knee
--                              extension velocity (minus the flexion rate, central differences
--                              at the marker rate), deg/s, at foot plant and at BR.
--   lead_knee_extension_angular_velo_max  its largest value from foot plant to MIR, deg/s (OBP
--                              does not state its window; its values never fall below its _br).
--   lead_knee_extension_from_fp_to_br  flexion at foot plant minus flexion at BR, deg: + when the
--                              knee extended between them (OBP's sign: its cohort is mostly +).
-- The centre of gravity (src/kin/com.h): the whole-body centre of mass of de Leva's (1996) 14
-- segments from the Appendix B markers (head, trunk, both arms, both legs and feet; NULL when any
-- is missing: a partial body is never renormalised), the segment constants in model_param
-- (017_body_com.sql).  OBP's is Visual3D's model centre of mass of its own segments.
--   max_cog_velo_x             the largest velocity of the centre of mass along the horizontal
--                              throw direction (OBP's x, toward home plate), m/s, from the
--                              trial's first frame to BR (central differences of its path).
--   cog_velo_pkh               that velocity at PKH (peak knee height, trial_event), m/s.
--   torso_rotation_min         the smallest trunk rotation (MODEL.md 3, deg) from the first frame
--                              to foot plant: the counter-rotation of the wind-up.  With
--                              pitchlab's zero (the chest facing the throw) a side-on trunk is
--                              about -90; OBP's zero is side-on, so OBP's value is about
--                              pitchlab's + 90 (as for torso_rotation_fp, sql/poi.sql).
-- The hips (pitchlab's columns; OBP publishes hip angles only in its full signal, not in its
-- poi table): the thigh frame (origin at Harrington's hip centre, z from the chord knee centre
-- to the hip, y the knee's axis; needs LTHI LKNE or RTHI RKNE beside the pelvis markers) in the
-- pelvis frame, Cardan Y-X-Z (flexion about the pelvis's lateral axis, then abduction, then
-- rotation about the thigh), deg.  Signs are clinical, flexion, abduction and internal rotation
-- + on either side; OBP's full signal has extension +, abduction +, external rotation +.
--   lead_hip_flexion_fp, lead_hip_abduction_fp, lead_hip_internal_rotation_fp,
--   lead_hip_flexion_br, lead_hip_abduction_br, lead_hip_internal_rotation_br
--                              the lead (glove-side) hip at foot plant and at BR.
--   rear_hip_flexion_fp, ..., rear_hip_internal_rotation_br  the rear hip, the same.
DROP VIEW IF EXISTS poi_lower_body;
CREATE VIEW poi_lower_body AS
SELECT b.trial_id,
       b.fp_event,
       100.0 * b.stride_length_m / b.height_m AS stride_length,
       b.stride_angle_rad * 57.29577951308232 AS stride_angle,
       b.pelvis_tilt_fp * 57.29577951308232 AS pelvis_anterior_tilt_fp,
       b.pelvis_lean_fp * 57.29577951308232 AS pelvis_lateral_tilt_fp,
       b.pelvis_rotation_fp * 57.29577951308232 AS pelvis_rotation_fp,
       b.hip_shoulder_separation_fp * 57.29577951308232 AS rotation_hip_shoulder_separation_fp,
       b.hip_shoulder_separation_max * 57.29577951308232 AS max_rotation_hip_shoulder_separation,
       b.rear_grf_x_max_n AS rear_grf_x_max,
       b.rear_grf_y_max_n AS rear_grf_y_max,
       b.rear_grf_z_max_n AS rear_grf_z_max,
       b.rear_grf_mag_max_n AS rear_grf_mag_max,
       b.lead_grf_x_max_n AS lead_grf_x_max,
       b.lead_grf_y_max_n AS lead_grf_y_max,
       b.lead_grf_z_max_n AS lead_grf_z_max,
       b.lead_grf_mag_max_n AS lead_grf_mag_max,
       b.rear_grf_angle_at_max_rad * 57.29577951308232 AS rear_grf_angle_at_max,
       b.lead_grf_angle_at_max_rad * 57.29577951308232 AS lead_grf_angle_at_max,
       b.rear_rfd_max_nps AS peak_rfd_rear,
       b.lead_rfd_max_nps AS peak_rfd_lead,
       b.max_pelvis_rotation_velocity_rps * 57.29577951308232 AS max_pelvis_rotational_velo,
       b.pelvis_to_torso_peak_s AS timing_peak_torso_to_peak_pelvis_rot_velo,
       b.lead_knee_flexion_fp * 57.29577951308232 AS lead_knee_flexion_fp,
       b.lead_knee_flexion_br * 57.29577951308232 AS lead_knee_flexion_br,
       b.lead_knee_extension_velocity_fp_rps * 57.29577951308232 AS lead_knee_extension_angular_velo_fp,
       b.lead_knee_extension_velocity_br_rps * 57.29577951308232 AS lead_knee_extension_angular_velo_br,
       b.lead_knee_extension_velocity_max_rps * 57.29577951308232 AS lead_knee_extension_angular_velo_max,
       b.lead_knee_extension_fp_br * 57.29577951308232 AS lead_knee_extension_from_fp_to_br,
       b.cog_velocity_max_mps AS max_cog_velo_x,
       b.cog_velocity_pkh_mps AS cog_velo_pkh,
       b.torso_rotation_min * 57.29577951308232 AS torso_rotation_min,
       b.lead_hip_flexion_fp * 57.29577951308232 AS lead_hip_flexion_fp,
       b.lead_hip_abduction_fp * 57.29577951308232 AS lead_hip_abduction_fp,
       b.lead_hip_internal_rotation_fp * 57.29577951308232 AS lead_hip_internal_rotation_fp,
       b.lead_hip_flexion_br * 57.29577951308232 AS lead_hip_flexion_br,
       b.lead_hip_abduction_br * 57.29577951308232 AS lead_hip_abduction_br,
       b.lead_hip_internal_rotation_br * 57.29577951308232 AS lead_hip_internal_rotation_br,
       b.rear_hip_flexion_fp * 57.29577951308232 AS rear_hip_flexion_fp,
       b.rear_hip_abduction_fp * 57.29577951308232 AS rear_hip_abduction_fp,
       b.rear_hip_internal_rotation_fp * 57.29577951308232 AS rear_hip_internal_rotation_fp,
       b.rear_hip_flexion_br * 57.29577951308232 AS rear_hip_flexion_br,
       b.rear_hip_abduction_br * 57.29577951308232 AS rear_hip_abduction_br,
       b.rear_hip_internal_rotation_br * 57.29577951308232 AS rear_hip_internal_rotation_br
FROM trial_lower_body b
JOIN trial t ON t.id = b.trial_id AND t.kind = 'pitch';
