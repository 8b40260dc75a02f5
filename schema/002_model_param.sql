-- 002_model_param.sql - the defaults of every model constant (MODEL.md), with sources.
--
-- Each row: name, value or text_value, unit, source, description.  Names group by stage:
-- signal processing (filter_, max_gap, deriv_), events (fc_, br_, mir_), GHJC (ghjc_),
-- segment parameters (mass_fraction_<body>_<table>), ball, muscle elements
-- (muscle_<name>_<property>), force-velocity (hill_), EMG (emg_), the pitch cycle (cycle_).
-- A study changes them with `pitchlab param set`; results record the parameter-set hash.

INSERT INTO model_param (name, value, text_value, unit, source, description) VALUES
-- MODEL.md 1: units and frames
('gravity',                     9.81,   NULL, 'm/s^2', 'MODEL.md 1', 'magnitude of gravity along -Z of the lab'),
-- MODEL.md 6: signal processing
('max_gap',                     10,     NULL, 'frames', 'MODEL.md 6', 'longest gap filled by cubic spline; longer gaps leave outputs NULL'),
('filter_cutoff_hz',            15,     NULL, 'Hz',    'MODEL.md 6; dissertation 4.4.2', 'Butterworth low-pass cutoff on marker coordinates (0 turns filtering off)'),
('filter_order',                4,      NULL, '1',     'MODEL.md 6', 'order of the zero-lag Butterworth (2nd order run forward and backward = 4)'),
('deriv_method',                NULL,   'central', '-', 'MODEL.md 6; dissertation Eq. 89/91', 'angular velocity and acceleration: central (differences) or spline (smoothing spline)'),
-- MODEL.md 2: GHJC fallback
('ghjc_offset_factor',          0.17,   NULL, '1',     'MODEL.md 2', 'GHJC offset from the acromion along -Z_T, as a fraction of |RSAC - EJC|'),
-- MODEL.md 7: events and the pitch cycle
('fc_force_threshold_n',        20,     NULL, 'N',     'MODEL.md 7', 'lead-foot contact: vertical plate force magnitude threshold'),
('fc_foot_speed_mps',           0.2,    NULL, 'm/s',   'MODEL.md 7', 'lead-foot contact without a plate: heel and toe marker speed threshold'),
('br_distance_m',               0.05,   NULL, 'm',     'MODEL.md 7', 'ball release: ball-to-hand distance increase over its pre-MER median'),
('br_median_frames',            20,     NULL, 'frames', 'MODEL.md 7', 'frames before MER over which the ball-to-hand median is taken'),
('br_wrist_lag_s',              0.0,    NULL, 's',     'MODEL.md 7 (no value given; pitchlab default)', 'ball release without ball markers or event: lag after peak wrist speed'),
('mir_window_s',                0.1,    NULL, 's',     'MODEL.md 7', 'maximal internal rotation is searched in this window after ball release'),
('cycle_points',                101,    NULL, '1',     'MODEL.md 7', 'samples of a normalised pitch cycle (FC = 0 %, MIR = 100 %)'),
('cycle_registration',          NULL,   'linear', '-', 'MODEL.md 7', 'linear (in time) or landmark (piecewise linear through FC, MER, BR, MIR)'),
-- MODEL.md 4: bodies
('segment_table',               NULL,   'clauser', '-', 'MODEL.md 4', 'segment mass fractions: clauser, dempster or deleva'),
('mass_fraction_trunk_clauser',     0.5070, NULL, '1', 'Clauser, McConville, Young 1969 (dissertation Table 2)', 'trunk mass / body mass'),
('mass_fraction_upper_arm_clauser', 0.0263, NULL, '1', 'Clauser, McConville, Young 1969 (dissertation Table 2)', 'upper arm mass / body mass'),
('mass_fraction_forearm_clauser',   0.0161, NULL, '1', 'Clauser, McConville, Young 1969 (dissertation Table 2)', 'forearm mass / body mass'),
('mass_fraction_hand_clauser',      0.0065, NULL, '1', 'Clauser, McConville, Young 1969 (dissertation Table 2)', 'hand mass / body mass'),
('mass_fraction_trunk_dempster',     0.497, NULL, '1', 'Dempster 1955 via Winter, Biomechanics and Motor Control of Human Movement, Table 4.1 (thorax-abdomen)', 'trunk mass / body mass'),
('mass_fraction_upper_arm_dempster', 0.028, NULL, '1', 'Dempster 1955 via Winter, Table 4.1', 'upper arm mass / body mass'),
('mass_fraction_forearm_dempster',   0.016, NULL, '1', 'Dempster 1955 via Winter, Table 4.1', 'forearm mass / body mass'),
('mass_fraction_hand_dempster',      0.006, NULL, '1', 'Dempster 1955 via Winter, Table 4.1', 'hand mass / body mass'),
('mass_fraction_trunk_deleva',     0.4346, NULL, '1', 'de Leva 1996, J Biomech 29:1223, Table 4 (male)', 'trunk mass / body mass'),
('mass_fraction_upper_arm_deleva', 0.0271, NULL, '1', 'de Leva 1996, Table 4 (male)', 'upper arm mass / body mass'),
('mass_fraction_forearm_deleva',   0.0162, NULL, '1', 'de Leva 1996, Table 4 (male)', 'forearm mass / body mass'),
('mass_fraction_hand_deleva',      0.0061, NULL, '1', 'de Leva 1996, Table 4 (male)', 'hand mass / body mass'),
('ball_mass_kg',                0.145,  NULL, 'kg',    'MODEL.md 4', 'baseball, a point mass at the hand end until ball release'),
('ball_mass_lagrange',          0,      NULL, '1',     'MODEL.md 4', '1 = the lagrange model carries the ball mass (dissertation: off)'),
('ball_mass_newton',            1,      NULL, '1',     'MODEL.md 4', '1 = the newton model carries the ball mass (Newtonian pitching model: on)'),
('ghjc_path',                   0,      NULL, '1',     'MODEL.md 4', '1 = the arm base follows the measured GHJC path instead of its trial-mean position in T'),
-- MODEL.md 5: muscle elements (Holzbaur et al., dissertation Table 1)
('muscle_stress_n_per_cm2',     35,     NULL, 'N/cm^2', 'MODEL.md 5', 'F_max = stress x PCSA'),
('muscle_k1_strain',            0.5,    NULL, '1',     'MODEL.md 5', 'K1 = F_max / (strain x rest length): passive element at F_max at 50 % strain'),
('muscle_k2_strain',            0.1,    NULL, '1',     'MODEL.md 5', 'K2 = F_max / (strain x rest length)'),
('muscle_vmax_lengths_per_s',   10,     NULL, '1/s',   'MODEL.md 5', 'v_max in rest lengths per second; mu = F_max / v_max'),
('hill_shortening_a',           0.25,   NULL, '1',     'MODEL.md 5', 'alpha = (1 - v) / (1 + v / a) while shortening'),
('hill_lengthening_max',        1.8,    NULL, '1',     'MODEL.md 5', 'alpha tends to this while lengthening'),
('hill_lengthening_b',          0.17,   NULL, '1',     'MODEL.md 5', 'alpha = max - (max - 1) / (1 + v / b) while lengthening'),
('muscle_pectoralis_major_pcsa_cm2', 15.9, NULL, 'cm^2', 'Holzbaur et al. 2005 (dissertation Table 1)', 'physiological cross-section'),
('muscle_pectoralis_major_rest_m',   0.202, NULL, 'm',  'Holzbaur et al. 2005 (dissertation Table 1)', 'rest length (scaled by segment lengths)'),
('muscle_deltoid_pcsa_cm2',          25.0, NULL, 'cm^2', 'Holzbaur et al. 2005 (dissertation Table 1)', 'physiological cross-section'),
('muscle_deltoid_rest_m',            0.181, NULL, 'm',  'Holzbaur et al. 2005 (dissertation Table 1)', 'rest length (scaled by segment lengths)'),
('muscle_infraspinatus_pcsa_cm2',    11.9, NULL, 'cm^2', 'Holzbaur et al. 2005 (dissertation Table 1)', 'physiological cross-section'),
('muscle_infraspinatus_rest_m',      0.140, NULL, 'm',  'Holzbaur et al. 2005 (dissertation Table 1)', 'rest length (scaled by segment lengths)'),
('muscle_biceps_pcsa_cm2',           8.2,  NULL, 'cm^2', 'Holzbaur et al. 2005 (dissertation Table 1)', 'physiological cross-section'),
('muscle_biceps_rest_m',             0.270, NULL, 'm',  'Holzbaur et al. 2005 (dissertation Table 1)', 'rest length (scaled by segment lengths)'),
('muscle_triceps_pcsa_cm2',          40.0, NULL, 'cm^2', 'Holzbaur et al. 2005 (dissertation Table 1)', 'physiological cross-section'),
('muscle_triceps_rest_m',            0.270, NULL, 'm',  'Holzbaur et al. 2005 (dissertation Table 1)', 'rest length (scaled by segment lengths)'),
-- MODEL.md 5: attachment points (insertion in the distal body's frame; x anterior, y medial, z proximal)
('muscle_biceps_insertion_z_m',      -0.02, NULL, 'm', 'MODEL.md 5; dissertation Table 7', 'biceps insertion on the forearm axis, distal of EJC'),
('muscle_triceps_insertion_z_m',      0.02, NULL, 'm', 'MODEL.md 5; dissertation Table 7', 'triceps insertion (olecranon), proximal of EJC'),
('muscle_deltoid_insertion_y_m',     -0.01, NULL, 'm', 'MODEL.md 5', 'deltoid insertion, lateral of the humeral shaft'),
('muscle_deltoid_insertion_z_l4',    -0.45, NULL, '1', 'MODEL.md 5', 'deltoid insertion along the humerus, fraction of L4'),
('muscle_pectoralis_major_insertion_x_m', 0.01, NULL, 'm', 'MODEL.md 5', 'pectoralis major insertion, anterior'),
('muscle_pectoralis_major_insertion_z_l4', -0.15, NULL, '1', 'MODEL.md 5', 'pectoralis major insertion along the humerus, fraction of L4'),
('muscle_infraspinatus_origin_x_m',  -0.01, NULL, 'm', 'MODEL.md 5', 'infraspinatus origin from trial-mean RSAA along X_T'),
('muscle_infraspinatus_origin_y_m',   0.08, NULL, 'm', 'MODEL.md 5', 'infraspinatus origin from trial-mean RSAA along Y_T'),
('muscle_infraspinatus_origin_z_m',  -0.05, NULL, 'm', 'MODEL.md 5', 'infraspinatus origin from trial-mean RSAA along Z_T'),
('muscle_infraspinatus_insertion_x_m', -0.018, NULL, 'm', 'MODEL.md 5', 'greater tuberosity, posterior of GHJC'),
('muscle_infraspinatus_insertion_y_m', -0.018, NULL, 'm', 'MODEL.md 5', 'greater tuberosity, lateral of GHJC'),
-- MODEL.md 8: EMG
('emg_rms_window',              30,     NULL, 'samples', 'MODEL.md 8; dissertation 4.4.1', 'moving RMS window of rectified EMG');
