-- dyn_insert_cycle.sql - one row of cycle_moment: ?1 trial, ?2 model, ?3 point, ?4 pct, then
-- the 28 moment columns in table order from ?5.
INSERT INTO cycle_moment (trial_id, model, point, pct,
    gh_abduction_net_nm, gh_abduction_drive_nm, gh_abduction_biceps_nm, gh_abduction_triceps_nm,
    gh_abduction_deltoid_nm, gh_abduction_pectoralis_major_nm, gh_abduction_infraspinatus_nm,
    gh_horizontal_abduction_net_nm, gh_horizontal_abduction_drive_nm,
    gh_horizontal_abduction_biceps_nm, gh_horizontal_abduction_triceps_nm,
    gh_horizontal_abduction_deltoid_nm, gh_horizontal_abduction_pectoralis_major_nm,
    gh_horizontal_abduction_infraspinatus_nm, gh_rotation_net_nm, gh_rotation_drive_nm,
    gh_rotation_biceps_nm, gh_rotation_triceps_nm, gh_rotation_deltoid_nm,
    gh_rotation_pectoralis_major_nm, gh_rotation_infraspinatus_nm, elbow_flexion_net_nm,
    elbow_flexion_drive_nm, elbow_flexion_biceps_nm, elbow_flexion_triceps_nm,
    elbow_flexion_deltoid_nm, elbow_flexion_pectoralis_major_nm, elbow_flexion_infraspinatus_nm)
VALUES (?1, ?2, ?3, ?4,
    ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24,
    ?25, ?26, ?27, ?28, ?29, ?30, ?31, ?32);
