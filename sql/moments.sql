-- moments.sql - the peaks of the joint moments that papers report, per trial and model
-- (MODEL.md 5 and 7).  Re-created by db.c whenever this file changes.
--
-- moment_summary: one row per trial and model whose dynamics are stored with status 'ok'
--   and whose pitch cycle exists (cycle_moment rows: pitching trials with all four events).
--   Peaks are taken over the pitch cycle's points (FC = 0 % to MIR = 100 %) and each comes
--   with the percent of the cycle where it occurs (`_pct`; the first point on a tie).
--   Moments are internal joint moments in N m with MODEL.md 3's clinical signs.
--     trial_id, model ('lagrange' or 'newton'), body_mass_kg (the mass used)
--     peak_gh_ir_net_nm / _pct        largest GH internal-rotation (gh_rotation, +) net moment
--     peak_gh_ir_drive_nm / _pct      the same of the drive moment (net minus the muscles)
--     peak_elbow_flexion_net_nm / _pct    largest elbow flexion net moment
--     peak_elbow_extension_net_nm / _pct  largest elbow extension net moment, as a positive
--                                     number (minus the flexion moment)
--     peak_<muscle>_<coord>_nm / _pct the signed moment of largest magnitude of each muscle
--                                     element about its main coordinate: biceps and triceps
--                                     on elbow_flexion, deltoid on gh_abduction,
--                                     pectoralis_major on gh_horizontal_abduction,
--                                     infraspinatus on gh_rotation
--     <coord>_net_nm_at_fc / _at_mer / _at_br  net moments of GH abduction, horizontal
--                                     abduction, rotation and elbow flexion at the exact
--                                     frame of each event (event_moment)
--     and the joint-load peaks of load_summary below (peak_elbow_varus_moment_nm ...), NULL
--     for dynamics stored before the loads existed.
--   How: two aggregate passes over cycle_moment, series by series in key order (no sort):
--   m, the largest value of each column (the smallest for the extension peak, the largest
--   magnitude for a muscle); pk, the smallest pct where the column equals it (pct grows with
--   the point, so that is the first point on a tie) and, for a magnitude, the first pct of +v
--   and of -v, whichever comes first giving the sign.  The value is m's own double, except
--   for a peak of exactly zero, where the per-trial subquery gives the first row's value and
--   with it the sign of its zero.  A correlated subquery per peak read and sorted the trial's
--   101 rows 17 times per trial and model (4.7 CPU-s on 6,516 trials against 2.8 s now); the
--   price is that a query of one trial's row evaluates both passes over every series.
DROP VIEW IF EXISTS moment_summary;
CREATE VIEW moment_summary AS
SELECT d.trial_id, d.model, d.body_mass_kg,
       CASE WHEN pk.m0 <> 0 OR pk.m0 IS NULL THEN pk.m0 ELSE (SELECT c.gh_rotation_net_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.gh_rotation_net_nm IS NOT NULL ORDER BY c.gh_rotation_net_nm DESC, c.point LIMIT 1) END AS peak_gh_ir_net_nm,
       pk.m0_pct AS peak_gh_ir_net_pct,
       CASE WHEN pk.m1 <> 0 OR pk.m1 IS NULL THEN pk.m1 ELSE (SELECT c.gh_rotation_drive_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.gh_rotation_drive_nm IS NOT NULL ORDER BY c.gh_rotation_drive_nm DESC, c.point LIMIT 1) END AS peak_gh_ir_drive_nm,
       pk.m1_pct AS peak_gh_ir_drive_pct,
       CASE WHEN pk.m2 <> 0 OR pk.m2 IS NULL THEN pk.m2 ELSE (SELECT c.elbow_flexion_net_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.elbow_flexion_net_nm IS NOT NULL ORDER BY c.elbow_flexion_net_nm DESC, c.point LIMIT 1) END AS peak_elbow_flexion_net_nm,
       pk.m2_pct AS peak_elbow_flexion_net_pct,
       CASE WHEN pk.m3 <> 0 OR pk.m3 IS NULL THEN -pk.m3 ELSE (SELECT -c.elbow_flexion_net_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND -c.elbow_flexion_net_nm IS NOT NULL ORDER BY -c.elbow_flexion_net_nm DESC, c.point LIMIT 1) END AS peak_elbow_extension_net_nm,
       pk.m3_pct AS peak_elbow_extension_net_pct,
       CASE WHEN pk.m4 <> 0 OR pk.m4 IS NULL THEN CASE WHEN (pk.m4_neg IS NULL OR pk.m4_pos < pk.m4_neg) THEN pk.m4 ELSE -pk.m4 END
            ELSE (SELECT c.elbow_flexion_biceps_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.elbow_flexion_biceps_nm IS NOT NULL ORDER BY abs(c.elbow_flexion_biceps_nm) DESC, c.point LIMIT 1) END AS peak_biceps_elbow_flexion_nm,
       CASE WHEN (pk.m4_neg IS NULL OR pk.m4_pos < pk.m4_neg) THEN pk.m4_pos ELSE pk.m4_neg END AS peak_biceps_elbow_flexion_pct,
       CASE WHEN pk.m5 <> 0 OR pk.m5 IS NULL THEN CASE WHEN (pk.m5_neg IS NULL OR pk.m5_pos < pk.m5_neg) THEN pk.m5 ELSE -pk.m5 END
            ELSE (SELECT c.elbow_flexion_triceps_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.elbow_flexion_triceps_nm IS NOT NULL ORDER BY abs(c.elbow_flexion_triceps_nm) DESC, c.point LIMIT 1) END AS peak_triceps_elbow_flexion_nm,
       CASE WHEN (pk.m5_neg IS NULL OR pk.m5_pos < pk.m5_neg) THEN pk.m5_pos ELSE pk.m5_neg END AS peak_triceps_elbow_flexion_pct,
       CASE WHEN pk.m6 <> 0 OR pk.m6 IS NULL THEN CASE WHEN (pk.m6_neg IS NULL OR pk.m6_pos < pk.m6_neg) THEN pk.m6 ELSE -pk.m6 END
            ELSE (SELECT c.gh_abduction_deltoid_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.gh_abduction_deltoid_nm IS NOT NULL ORDER BY abs(c.gh_abduction_deltoid_nm) DESC, c.point LIMIT 1) END AS peak_deltoid_gh_abduction_nm,
       CASE WHEN (pk.m6_neg IS NULL OR pk.m6_pos < pk.m6_neg) THEN pk.m6_pos ELSE pk.m6_neg END AS peak_deltoid_gh_abduction_pct,
       CASE WHEN pk.m7 <> 0 OR pk.m7 IS NULL THEN CASE WHEN (pk.m7_neg IS NULL OR pk.m7_pos < pk.m7_neg) THEN pk.m7 ELSE -pk.m7 END
            ELSE (SELECT c.gh_horizontal_abduction_pectoralis_major_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.gh_horizontal_abduction_pectoralis_major_nm IS NOT NULL ORDER BY abs(c.gh_horizontal_abduction_pectoralis_major_nm) DESC, c.point LIMIT 1) END AS peak_pectoralis_major_gh_horizontal_abduction_nm,
       CASE WHEN (pk.m7_neg IS NULL OR pk.m7_pos < pk.m7_neg) THEN pk.m7_pos ELSE pk.m7_neg END AS peak_pectoralis_major_gh_horizontal_abduction_pct,
       CASE WHEN pk.m8 <> 0 OR pk.m8 IS NULL THEN CASE WHEN (pk.m8_neg IS NULL OR pk.m8_pos < pk.m8_neg) THEN pk.m8 ELSE -pk.m8 END
            ELSE (SELECT c.gh_rotation_infraspinatus_nm FROM cycle_moment c WHERE c.trial_id = d.trial_id AND c.model = d.model
                 AND c.gh_rotation_infraspinatus_nm IS NOT NULL ORDER BY abs(c.gh_rotation_infraspinatus_nm) DESC, c.point LIMIT 1) END AS peak_infraspinatus_gh_rotation_nm,
       CASE WHEN (pk.m8_neg IS NULL OR pk.m8_pos < pk.m8_neg) THEN pk.m8_pos ELSE pk.m8_neg END AS peak_infraspinatus_gh_rotation_pct,
       (SELECT e.gh_abduction_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'FC') AS gh_abduction_net_nm_at_fc,
       (SELECT e.gh_horizontal_abduction_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'FC') AS gh_horizontal_abduction_net_nm_at_fc,
       (SELECT e.gh_rotation_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'FC') AS gh_rotation_net_nm_at_fc,
       (SELECT e.elbow_flexion_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'FC') AS elbow_flexion_net_nm_at_fc,
       (SELECT e.gh_abduction_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'MER') AS gh_abduction_net_nm_at_mer,
       (SELECT e.gh_horizontal_abduction_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'MER') AS gh_horizontal_abduction_net_nm_at_mer,
       (SELECT e.gh_rotation_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'MER') AS gh_rotation_net_nm_at_mer,
       (SELECT e.elbow_flexion_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'MER') AS elbow_flexion_net_nm_at_mer,
       (SELECT e.gh_abduction_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'BR') AS gh_abduction_net_nm_at_br,
       (SELECT e.gh_horizontal_abduction_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'BR') AS gh_horizontal_abduction_net_nm_at_br,
       (SELECT e.gh_rotation_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'BR') AS gh_rotation_net_nm_at_br,
       (SELECT e.elbow_flexion_net_nm FROM event_moment e WHERE e.trial_id = d.trial_id AND e.model = d.model
        AND e.event = 'BR') AS elbow_flexion_net_nm_at_br,
       l.peak_elbow_varus_moment_nm, l.peak_elbow_varus_moment_frame, l.peak_elbow_varus_moment_pct,
       l.peak_elbow_varus_moment_pct_bw_ht, l.peak_elbow_varus_moment_nm_per_kg,
       l.peak_shoulder_internal_rotation_moment_nm, l.peak_shoulder_internal_rotation_moment_frame,
       l.peak_shoulder_internal_rotation_moment_pct, l.peak_shoulder_internal_rotation_moment_pct_bw_ht,
       l.peak_shoulder_internal_rotation_moment_nm_per_kg,
       l.peak_shoulder_compressive_force_n, l.peak_shoulder_compressive_force_frame,
       l.peak_shoulder_compressive_force_pct, l.peak_shoulder_compressive_force_pct_bw,
       l.peak_shoulder_anterior_force_n, l.peak_shoulder_anterior_force_frame, l.peak_shoulder_anterior_force_pct,
       l.peak_shoulder_anterior_force_pct_bw,
       l.peak_elbow_compressive_force_n, l.peak_elbow_compressive_force_frame, l.peak_elbow_compressive_force_pct,
       l.peak_elbow_compressive_force_pct_bw
FROM trial_dynamics d
CROSS JOIN (SELECT c.trial_id, c.model,
              min(CASE WHEN c.gh_rotation_net_nm = m.m0 THEN c.pct END) AS m0_pct,
              min(CASE WHEN c.gh_rotation_drive_nm = m.m1 THEN c.pct END) AS m1_pct,
              min(CASE WHEN c.elbow_flexion_net_nm = m.m2 THEN c.pct END) AS m2_pct,
              min(CASE WHEN c.elbow_flexion_net_nm = m.m3 THEN c.pct END) AS m3_pct,
              min(CASE WHEN c.elbow_flexion_biceps_nm = m.m4 THEN c.pct END) AS m4_pos,
              min(CASE WHEN c.elbow_flexion_biceps_nm = -m.m4 THEN c.pct END) AS m4_neg,
              m.m4 AS m4,
              min(CASE WHEN c.elbow_flexion_triceps_nm = m.m5 THEN c.pct END) AS m5_pos,
              min(CASE WHEN c.elbow_flexion_triceps_nm = -m.m5 THEN c.pct END) AS m5_neg,
              m.m5 AS m5,
              min(CASE WHEN c.gh_abduction_deltoid_nm = m.m6 THEN c.pct END) AS m6_pos,
              min(CASE WHEN c.gh_abduction_deltoid_nm = -m.m6 THEN c.pct END) AS m6_neg,
              m.m6 AS m6,
              min(CASE WHEN c.gh_horizontal_abduction_pectoralis_major_nm = m.m7 THEN c.pct END) AS m7_pos,
              min(CASE WHEN c.gh_horizontal_abduction_pectoralis_major_nm = -m.m7 THEN c.pct END) AS m7_neg,
              m.m7 AS m7,
              min(CASE WHEN c.gh_rotation_infraspinatus_nm = m.m8 THEN c.pct END) AS m8_pos,
              min(CASE WHEN c.gh_rotation_infraspinatus_nm = -m.m8 THEN c.pct END) AS m8_neg,
              m.m8 AS m8,
              m.m0 AS m0,
              m.m1 AS m1,
              m.m2 AS m2,
              m.m3 AS m3
      FROM cycle_moment c
      CROSS JOIN (SELECT trial_id, model,
                   max(gh_rotation_net_nm) AS m0,
                   max(gh_rotation_drive_nm) AS m1,
                   max(elbow_flexion_net_nm) AS m2,
                   min(elbow_flexion_net_nm) AS m3,
                   max(abs(elbow_flexion_biceps_nm)) AS m4,
                   max(abs(elbow_flexion_triceps_nm)) AS m5,
                   max(abs(gh_abduction_deltoid_nm)) AS m6,
                   max(abs(gh_horizontal_abduction_pectoralis_major_nm)) AS m7,
                   max(abs(gh_rotation_infraspinatus_nm)) AS m8
            FROM cycle_moment GROUP BY trial_id, model) m ON m.trial_id = c.trial_id AND m.model = c.model
      GROUP BY c.trial_id, c.model) pk ON pk.trial_id = d.trial_id AND pk.model = d.model
LEFT JOIN load_summary l ON l.trial_id = d.trial_id AND l.model = d.model
WHERE d.status = 'ok';

-- load_peak_normalised: every row of load_peak (schema/007_loads.sql: the largest and smallest
--   value of each of the 36 joint-load components over FC..MIR at full rate, with frame and
--   percent of the cycle) beside its normalised forms (MODEL.md 4b):
--     body_mass_kg     the mass the dynamics used (trial_dynamics)
--     height_m         the pitcher's latest anthropometrics row with a height (NULL: none)
--     max_pct_bw, min_pct_bw         forces: 100 F / (m g) (% body weight); NULL for moments
--     max_pct_bw_ht, min_pct_bw_ht   moments: 100 M / (m g h) (% body weight x height);
--                                    NULL for forces or without a height
--     max_nm_per_kg, min_nm_per_kg   moments: M / m (N m / kg); NULL for forces
--   g is model_param gravity.
DROP VIEW IF EXISTS load_peak_normalised;
CREATE VIEW load_peak_normalised AS
SELECT p.trial_id, p.model, p.component, p.max_value, p.max_frame, p.max_pct, p.min_value, p.min_frame, p.min_pct,
       d.body_mass_kg, h.height_m,
       CASE WHEN p.component LIKE '%force%' THEN 100.0 * p.max_value / (d.body_mass_kg * g.value) END AS max_pct_bw,
       CASE WHEN p.component LIKE '%force%' THEN 100.0 * p.min_value / (d.body_mass_kg * g.value) END AS min_pct_bw,
       CASE WHEN p.component LIKE '%moment%' THEN 100.0 * p.max_value / (d.body_mass_kg * g.value * h.height_m) END
           AS max_pct_bw_ht,
       CASE WHEN p.component LIKE '%moment%' THEN 100.0 * p.min_value / (d.body_mass_kg * g.value * h.height_m) END
           AS min_pct_bw_ht,
       CASE WHEN p.component LIKE '%moment%' THEN p.max_value / d.body_mass_kg END AS max_nm_per_kg,
       CASE WHEN p.component LIKE '%moment%' THEN p.min_value / d.body_mass_kg END AS min_nm_per_kg
FROM load_peak p
JOIN trial_dynamics d ON d.trial_id = p.trial_id AND d.model = p.model
JOIN trial t ON t.id = p.trial_id
LEFT JOIN session s ON s.id = t.session_id
LEFT JOIN (SELECT a.pitcher_id, a.height_m FROM anthropometrics a
           WHERE a.height_m IS NOT NULL
             AND a.id = (SELECT a2.id FROM anthropometrics a2 WHERE a2.pitcher_id = a.pitcher_id AND a2.height_m IS NOT NULL
                         ORDER BY a2.measured_on IS NULL, a2.measured_on DESC, a2.id DESC LIMIT 1)) h
       ON h.pitcher_id = s.pitcher_id
CROSS JOIN (SELECT value FROM model_param WHERE name = 'gravity') g;

-- load_summary: one row per trial and model with load peaks (pitching trials whose four
--   events were found), the peaks the field reports (MODEL.md 4b; Fleisig et al. 1995; OBP),
--   each the largest value over FC..MIR at full rate with its frame (0-based), its percent of
--   the pitch cycle and its normalised forms (load_peak_normalised):
--     peak_elbow_varus_moment_nm ...      elbow_moment_x_nm (varus +): _frame, _pct,
--                                         _pct_bw_ht, _nm_per_kg
--     peak_shoulder_internal_rotation_moment_nm ...  shoulder_moment_z_nm (internal +)
--     peak_shoulder_compressive_force_n ...  shoulder_force_z_n (compressive +, resisting
--                                         distraction): _frame, _pct, _pct_bw
--     peak_shoulder_anterior_force_n ...  shoulder_force_x_n (anterior +)
--     peak_elbow_compressive_force_n ...  elbow_force_z_n (compressive +)
DROP VIEW IF EXISTS load_summary;
CREATE VIEW load_summary AS
SELECT d.trial_id, d.model, d.body_mass_kg, v.height_m,
       v.max_value AS peak_elbow_varus_moment_nm, v.max_frame AS peak_elbow_varus_moment_frame,
       v.max_pct AS peak_elbow_varus_moment_pct, v.max_pct_bw_ht AS peak_elbow_varus_moment_pct_bw_ht,
       v.max_nm_per_kg AS peak_elbow_varus_moment_nm_per_kg,
       ir.max_value AS peak_shoulder_internal_rotation_moment_nm, ir.max_frame AS peak_shoulder_internal_rotation_moment_frame,
       ir.max_pct AS peak_shoulder_internal_rotation_moment_pct,
       ir.max_pct_bw_ht AS peak_shoulder_internal_rotation_moment_pct_bw_ht,
       ir.max_nm_per_kg AS peak_shoulder_internal_rotation_moment_nm_per_kg,
       sc.max_value AS peak_shoulder_compressive_force_n, sc.max_frame AS peak_shoulder_compressive_force_frame,
       sc.max_pct AS peak_shoulder_compressive_force_pct, sc.max_pct_bw AS peak_shoulder_compressive_force_pct_bw,
       sa.max_value AS peak_shoulder_anterior_force_n, sa.max_frame AS peak_shoulder_anterior_force_frame,
       sa.max_pct AS peak_shoulder_anterior_force_pct, sa.max_pct_bw AS peak_shoulder_anterior_force_pct_bw,
       ec.max_value AS peak_elbow_compressive_force_n, ec.max_frame AS peak_elbow_compressive_force_frame,
       ec.max_pct AS peak_elbow_compressive_force_pct, ec.max_pct_bw AS peak_elbow_compressive_force_pct_bw
FROM trial_dynamics d
JOIN load_peak_normalised v ON v.trial_id = d.trial_id AND v.model = d.model AND v.component = 'elbow_moment_x_nm'
JOIN load_peak_normalised ir ON ir.trial_id = d.trial_id AND ir.model = d.model AND ir.component = 'shoulder_moment_z_nm'
JOIN load_peak_normalised sc ON sc.trial_id = d.trial_id AND sc.model = d.model AND sc.component = 'shoulder_force_z_n'
JOIN load_peak_normalised sa ON sa.trial_id = d.trial_id AND sa.model = d.model AND sa.component = 'shoulder_force_x_n'
JOIN load_peak_normalised ec ON ec.trial_id = d.trial_id AND ec.model = d.model AND ec.component = 'elbow_force_z_n'
WHERE d.status = 'ok';
