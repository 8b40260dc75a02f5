-- loads.sql - the joint loads of MODEL.md 4b (schema/007_loads.sql) beside their normalised
-- forms, over the pitch cycle and at the events.  Re-created by db.c whenever this file
-- changes.  The peaks' normalised forms are load_peak_normalised and load_summary
-- (sql/moments.sql).
--
-- Normalised forms (MODEL.md 4b), with m the body mass the dynamics used
-- (trial_dynamics.body_mass_kg), g model_param gravity and h the pitcher's latest
-- anthropometrics height (NULL without one):
--   <joint>_[prox_]force_<axis>_pct_bw        100 F / (m g): % body weight
--   <joint>_[prox_]moment_<axis>_pct_bw_ht    100 M / (m g h): % body weight x height
--   <joint>_[prox_]moment_<axis>_nm_per_kg    M / m: N m / kg

-- load_normalised: the rows of cycle_load and of event_load with the keys of both tables
-- (point NULL on an event's row; event and frame NULL on a cycle point's row): trial_id, model,
-- point, pct, the 36 raw components, event, frame, then body_mass_kg, height_m and the
-- normalised forms above.  The two views after it are its halves, so that the normalised forms
-- are written once.
DROP VIEW IF EXISTS cycle_load_normalised;
DROP VIEW IF EXISTS event_load_normalised;
DROP VIEW IF EXISTS load_normalised;
CREATE VIEW load_normalised AS
SELECT x.*, d.body_mass_kg, h.height_m,
       100.0 * x.shoulder_force_x_n / (d.body_mass_kg * g.value) AS shoulder_force_x_pct_bw,
       100.0 * x.shoulder_force_y_n / (d.body_mass_kg * g.value) AS shoulder_force_y_pct_bw,
       100.0 * x.shoulder_force_z_n / (d.body_mass_kg * g.value) AS shoulder_force_z_pct_bw,
       100.0 * x.shoulder_prox_force_x_n / (d.body_mass_kg * g.value) AS shoulder_prox_force_x_pct_bw,
       100.0 * x.shoulder_prox_force_y_n / (d.body_mass_kg * g.value) AS shoulder_prox_force_y_pct_bw,
       100.0 * x.shoulder_prox_force_z_n / (d.body_mass_kg * g.value) AS shoulder_prox_force_z_pct_bw,
       100.0 * x.elbow_force_x_n / (d.body_mass_kg * g.value) AS elbow_force_x_pct_bw,
       100.0 * x.elbow_force_y_n / (d.body_mass_kg * g.value) AS elbow_force_y_pct_bw,
       100.0 * x.elbow_force_z_n / (d.body_mass_kg * g.value) AS elbow_force_z_pct_bw,
       100.0 * x.elbow_prox_force_x_n / (d.body_mass_kg * g.value) AS elbow_prox_force_x_pct_bw,
       100.0 * x.elbow_prox_force_y_n / (d.body_mass_kg * g.value) AS elbow_prox_force_y_pct_bw,
       100.0 * x.elbow_prox_force_z_n / (d.body_mass_kg * g.value) AS elbow_prox_force_z_pct_bw,
       100.0 * x.wrist_force_x_n / (d.body_mass_kg * g.value) AS wrist_force_x_pct_bw,
       100.0 * x.wrist_force_y_n / (d.body_mass_kg * g.value) AS wrist_force_y_pct_bw,
       100.0 * x.wrist_force_z_n / (d.body_mass_kg * g.value) AS wrist_force_z_pct_bw,
       100.0 * x.wrist_prox_force_x_n / (d.body_mass_kg * g.value) AS wrist_prox_force_x_pct_bw,
       100.0 * x.wrist_prox_force_y_n / (d.body_mass_kg * g.value) AS wrist_prox_force_y_pct_bw,
       100.0 * x.wrist_prox_force_z_n / (d.body_mass_kg * g.value) AS wrist_prox_force_z_pct_bw,
       100.0 * x.shoulder_moment_x_nm / (d.body_mass_kg * g.value * h.height_m) AS shoulder_moment_x_pct_bw_ht,
       100.0 * x.shoulder_moment_y_nm / (d.body_mass_kg * g.value * h.height_m) AS shoulder_moment_y_pct_bw_ht,
       100.0 * x.shoulder_moment_z_nm / (d.body_mass_kg * g.value * h.height_m) AS shoulder_moment_z_pct_bw_ht,
       100.0 * x.shoulder_prox_moment_x_nm / (d.body_mass_kg * g.value * h.height_m) AS shoulder_prox_moment_x_pct_bw_ht,
       100.0 * x.shoulder_prox_moment_y_nm / (d.body_mass_kg * g.value * h.height_m) AS shoulder_prox_moment_y_pct_bw_ht,
       100.0 * x.shoulder_prox_moment_z_nm / (d.body_mass_kg * g.value * h.height_m) AS shoulder_prox_moment_z_pct_bw_ht,
       100.0 * x.elbow_moment_x_nm / (d.body_mass_kg * g.value * h.height_m) AS elbow_moment_x_pct_bw_ht,
       100.0 * x.elbow_moment_y_nm / (d.body_mass_kg * g.value * h.height_m) AS elbow_moment_y_pct_bw_ht,
       100.0 * x.elbow_moment_z_nm / (d.body_mass_kg * g.value * h.height_m) AS elbow_moment_z_pct_bw_ht,
       100.0 * x.elbow_prox_moment_x_nm / (d.body_mass_kg * g.value * h.height_m) AS elbow_prox_moment_x_pct_bw_ht,
       100.0 * x.elbow_prox_moment_y_nm / (d.body_mass_kg * g.value * h.height_m) AS elbow_prox_moment_y_pct_bw_ht,
       100.0 * x.elbow_prox_moment_z_nm / (d.body_mass_kg * g.value * h.height_m) AS elbow_prox_moment_z_pct_bw_ht,
       100.0 * x.wrist_moment_x_nm / (d.body_mass_kg * g.value * h.height_m) AS wrist_moment_x_pct_bw_ht,
       100.0 * x.wrist_moment_y_nm / (d.body_mass_kg * g.value * h.height_m) AS wrist_moment_y_pct_bw_ht,
       100.0 * x.wrist_moment_z_nm / (d.body_mass_kg * g.value * h.height_m) AS wrist_moment_z_pct_bw_ht,
       100.0 * x.wrist_prox_moment_x_nm / (d.body_mass_kg * g.value * h.height_m) AS wrist_prox_moment_x_pct_bw_ht,
       100.0 * x.wrist_prox_moment_y_nm / (d.body_mass_kg * g.value * h.height_m) AS wrist_prox_moment_y_pct_bw_ht,
       100.0 * x.wrist_prox_moment_z_nm / (d.body_mass_kg * g.value * h.height_m) AS wrist_prox_moment_z_pct_bw_ht,
       x.shoulder_moment_x_nm / d.body_mass_kg AS shoulder_moment_x_nm_per_kg,
       x.shoulder_moment_y_nm / d.body_mass_kg AS shoulder_moment_y_nm_per_kg,
       x.shoulder_moment_z_nm / d.body_mass_kg AS shoulder_moment_z_nm_per_kg,
       x.shoulder_prox_moment_x_nm / d.body_mass_kg AS shoulder_prox_moment_x_nm_per_kg,
       x.shoulder_prox_moment_y_nm / d.body_mass_kg AS shoulder_prox_moment_y_nm_per_kg,
       x.shoulder_prox_moment_z_nm / d.body_mass_kg AS shoulder_prox_moment_z_nm_per_kg,
       x.elbow_moment_x_nm / d.body_mass_kg AS elbow_moment_x_nm_per_kg,
       x.elbow_moment_y_nm / d.body_mass_kg AS elbow_moment_y_nm_per_kg,
       x.elbow_moment_z_nm / d.body_mass_kg AS elbow_moment_z_nm_per_kg,
       x.elbow_prox_moment_x_nm / d.body_mass_kg AS elbow_prox_moment_x_nm_per_kg,
       x.elbow_prox_moment_y_nm / d.body_mass_kg AS elbow_prox_moment_y_nm_per_kg,
       x.elbow_prox_moment_z_nm / d.body_mass_kg AS elbow_prox_moment_z_nm_per_kg,
       x.wrist_moment_x_nm / d.body_mass_kg AS wrist_moment_x_nm_per_kg,
       x.wrist_moment_y_nm / d.body_mass_kg AS wrist_moment_y_nm_per_kg,
       x.wrist_moment_z_nm / d.body_mass_kg AS wrist_moment_z_nm_per_kg,
       x.wrist_prox_moment_x_nm / d.body_mass_kg AS wrist_prox_moment_x_nm_per_kg,
       x.wrist_prox_moment_y_nm / d.body_mass_kg AS wrist_prox_moment_y_nm_per_kg,
       x.wrist_prox_moment_z_nm / d.body_mass_kg AS wrist_prox_moment_z_nm_per_kg
FROM (SELECT c.*, NULL AS event, NULL AS frame FROM cycle_load c
      UNION ALL
      SELECT e.trial_id, e.model, NULL, e.pct,
             e.shoulder_force_x_n, e.shoulder_force_y_n, e.shoulder_force_z_n, e.shoulder_moment_x_nm, e.shoulder_moment_y_nm, e.shoulder_moment_z_nm,
             e.shoulder_prox_force_x_n, e.shoulder_prox_force_y_n, e.shoulder_prox_force_z_n, e.shoulder_prox_moment_x_nm, e.shoulder_prox_moment_y_nm, e.shoulder_prox_moment_z_nm,
             e.elbow_force_x_n, e.elbow_force_y_n, e.elbow_force_z_n, e.elbow_moment_x_nm, e.elbow_moment_y_nm, e.elbow_moment_z_nm,
             e.elbow_prox_force_x_n, e.elbow_prox_force_y_n, e.elbow_prox_force_z_n, e.elbow_prox_moment_x_nm, e.elbow_prox_moment_y_nm, e.elbow_prox_moment_z_nm,
             e.wrist_force_x_n, e.wrist_force_y_n, e.wrist_force_z_n, e.wrist_moment_x_nm, e.wrist_moment_y_nm, e.wrist_moment_z_nm,
             e.wrist_prox_force_x_n, e.wrist_prox_force_y_n, e.wrist_prox_force_z_n, e.wrist_prox_moment_x_nm, e.wrist_prox_moment_y_nm, e.wrist_prox_moment_z_nm,
             e.event, e.frame
      FROM event_load e) x
JOIN trial_dynamics d ON d.trial_id = x.trial_id AND d.model = x.model
JOIN trial t ON t.id = x.trial_id
LEFT JOIN session s ON s.id = t.session_id
LEFT JOIN (SELECT a.pitcher_id, a.height_m FROM anthropometrics a
           WHERE a.height_m IS NOT NULL
             AND a.id = (SELECT a2.id FROM anthropometrics a2 WHERE a2.pitcher_id = a.pitcher_id AND a2.height_m IS NOT NULL
                         ORDER BY a2.measured_on IS NULL, a2.measured_on DESC, a2.id DESC LIMIT 1)) h
       ON h.pitcher_id = s.pitcher_id
CROSS JOIN (SELECT value FROM model_param WHERE name = 'gravity') g;

-- cycle_load_normalised: the rows of cycle_load (event and frame NULL).
CREATE VIEW cycle_load_normalised AS SELECT * FROM load_normalised WHERE point IS NOT NULL;

-- event_load_normalised: the rows of event_load (point NULL).
CREATE VIEW event_load_normalised AS SELECT * FROM load_normalised WHERE event IS NOT NULL;
