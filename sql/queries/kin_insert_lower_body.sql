-- kin_insert_lower_body.sql - one trial_lower_body row (008_lower_body.sql, 017_body_com.sql), in column order.
INSERT INTO trial_lower_body (trial_id, fp_event, fp_frame, height_m, mass_kg, stride_length_m, stride_angle_rad,
    pelvis_tilt_fp, pelvis_lean_fp, pelvis_rotation_fp, hip_shoulder_separation_fp, hip_shoulder_separation_max,
    lead_plate_idx, lead_grf_x_max_n, lead_grf_y_max_n, lead_grf_z_max_n, lead_grf_mag_max_n, lead_rfd_max_nps,
    rear_plate_idx, rear_grf_x_max_n, rear_grf_y_max_n, rear_grf_z_max_n, rear_grf_mag_max_n, rear_rfd_max_nps,
    grf_filter_cutoff_hz, lead_grf_angle_at_max_rad, rear_grf_angle_at_max_rad, max_pelvis_rotation_velocity_rps,
    pelvis_to_torso_peak_s, lead_knee_flexion_fp, lead_knee_flexion_br, lead_knee_extension_velocity_fp_rps,
    lead_knee_extension_velocity_br_rps, lead_knee_extension_velocity_max_rps, lead_knee_extension_fp_br,
    cog_velocity_max_mps, cog_velocity_pkh_mps, torso_rotation_min,
    lead_hip_flexion_fp, lead_hip_abduction_fp, lead_hip_internal_rotation_fp,
    lead_hip_flexion_br, lead_hip_abduction_br, lead_hip_internal_rotation_br,
    rear_hip_flexion_fp, rear_hip_abduction_fp, rear_hip_internal_rotation_fp,
    rear_hip_flexion_br, rear_hip_abduction_br, rear_hip_internal_rotation_br)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23,
    ?24, ?25, ?26, ?27, ?28, ?29, ?30, ?31, ?32, ?33, ?34, ?35, ?36, ?37, ?38, ?39, ?40, ?41, ?42, ?43, ?44,
    ?45, ?46, ?47, ?48, ?49, ?50);
