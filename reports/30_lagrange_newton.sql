-- title: Table 3. Lagrangian vs Newtonian model: Pearson r between group-mean moment curves
-- note: r between the group-mean pitch-cycle curves of the Lagrangian model and of the
-- note: Newton-Euler model with the ball (dissertation Tables 18 and 20), over the whole
-- note: cycle (FC-MIR) and over FC-BR only (BR at its mean percentage for the group).
-- note: "With muscle elements" compares the Lagrangian drive moment (net minus the muscle
-- note: elements, the dissertation's "Lagrangian joint moment including muscle elements") with
-- note: the Newtonian net moment; "rigid" compares the two net moments (Fig. 114: elements
-- note: removed).  Pitch type "all": every pitch.
-- empty: pitchlab compute --model both
--
-- report_lagrange_newton: coordinate, pitch_type ('all' for every pitch), curve points,
-- r_with_muscles, r_with_muscles_fc_br, r_rigid, r_rigid_fc_br.
-- The group-mean curves come from one aggregation per grouping (pitch type, and all pitches)
-- over cycle_moment, each model's columns averaged separately; only the 101-point means are
-- then laid out per coordinate.  The cycle rows are decoded once into a MATERIALIZED table
-- first (grouped straight from the view, SQLite sorts the series' BLOBs by point and decodes
-- one per row), of the columns used only (each is a pitchlab_series call per point and trial).
DROP VIEW IF EXISTS report_moment_long;
DROP VIEW IF EXISTS report_lagrange_newton;
CREATE VIEW report_lagrange_newton AS
WITH cyc_rows AS MATERIALIZED (SELECT trial_id, model, point, pct, gh_abduction_net_nm,
    gh_abduction_drive_nm, gh_horizontal_abduction_net_nm, gh_horizontal_abduction_drive_nm,
    gh_rotation_net_nm, gh_rotation_drive_nm, elbow_flexion_net_nm, elbow_flexion_drive_nm FROM cycle_moment),
per AS MATERIALIZED (
    SELECT p.pitch_type AS grp, c.point, avg(c.pct) AS pct,
           avg(CASE WHEN c.model = 'lagrange' THEN c.gh_abduction_drive_nm END) AS ld1, avg(CASE WHEN c.model = 'lagrange' THEN c.gh_abduction_net_nm END) AS ln1, avg(CASE WHEN c.model = 'newton' THEN c.gh_abduction_net_nm END) AS nn1,
           avg(CASE WHEN c.model = 'lagrange' THEN c.gh_horizontal_abduction_drive_nm END) AS ld2, avg(CASE WHEN c.model = 'lagrange' THEN c.gh_horizontal_abduction_net_nm END) AS ln2, avg(CASE WHEN c.model = 'newton' THEN c.gh_horizontal_abduction_net_nm END) AS nn2,
           avg(CASE WHEN c.model = 'lagrange' THEN c.gh_rotation_drive_nm END) AS ld3, avg(CASE WHEN c.model = 'lagrange' THEN c.gh_rotation_net_nm END) AS ln3, avg(CASE WHEN c.model = 'newton' THEN c.gh_rotation_net_nm END) AS nn3,
           avg(CASE WHEN c.model = 'lagrange' THEN c.elbow_flexion_drive_nm END) AS ld4, avg(CASE WHEN c.model = 'lagrange' THEN c.elbow_flexion_net_nm END) AS ln4, avg(CASE WHEN c.model = 'newton' THEN c.elbow_flexion_net_nm END) AS nn4
    FROM cyc_rows c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
    WHERE p.pitch_type IS NOT NULL GROUP BY p.pitch_type, c.point
    UNION ALL
    SELECT 'all', c.point, avg(c.pct),
           avg(CASE WHEN c.model = 'lagrange' THEN c.gh_abduction_drive_nm END) AS ld1, avg(CASE WHEN c.model = 'lagrange' THEN c.gh_abduction_net_nm END) AS ln1, avg(CASE WHEN c.model = 'newton' THEN c.gh_abduction_net_nm END) AS nn1,
           avg(CASE WHEN c.model = 'lagrange' THEN c.gh_horizontal_abduction_drive_nm END) AS ld2, avg(CASE WHEN c.model = 'lagrange' THEN c.gh_horizontal_abduction_net_nm END) AS ln2, avg(CASE WHEN c.model = 'newton' THEN c.gh_horizontal_abduction_net_nm END) AS nn2,
           avg(CASE WHEN c.model = 'lagrange' THEN c.gh_rotation_drive_nm END) AS ld3, avg(CASE WHEN c.model = 'lagrange' THEN c.gh_rotation_net_nm END) AS ln3, avg(CASE WHEN c.model = 'newton' THEN c.gh_rotation_net_nm END) AS nn3,
           avg(CASE WHEN c.model = 'lagrange' THEN c.elbow_flexion_drive_nm END) AS ld4, avg(CASE WHEN c.model = 'lagrange' THEN c.elbow_flexion_net_nm END) AS ln4, avg(CASE WHEN c.model = 'newton' THEN c.elbow_flexion_net_nm END) AS nn4
    FROM cyc_rows c JOIN trial p ON p.id = c.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
    GROUP BY c.point
),
means AS (
    SELECT grp, 1 AS ord, 'GH abduction' AS coordinate, point, pct, ld1 AS l_drive, ln1 AS l_net, nn1 AS n_net FROM per
    UNION ALL SELECT grp, 2 AS ord, 'GH horizontal abduction' AS coordinate, point, pct, ld2 AS l_drive, ln2 AS l_net, nn2 AS n_net FROM per
    UNION ALL SELECT grp, 3 AS ord, 'GH rotation' AS coordinate, point, pct, ld3 AS l_drive, ln3 AS l_net, nn3 AS n_net FROM per
    UNION ALL SELECT grp, 4 AS ord, 'Elbow flexion' AS coordinate, point, pct, ld4 AS l_drive, ln4 AS l_net, nn4 AS n_net FROM per
),
br AS (
    SELECT p.pitch_type AS grp, avg(e.pct) AS br_pct FROM trial_event e JOIN trial p ON p.id = e.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL
    WHERE e.event = 'BR' GROUP BY p.pitch_type
    UNION ALL
    SELECT 'all', avg(e.pct) FROM trial_event e JOIN trial p ON p.id = e.trial_id AND p.kind = 'pitch' AND p.session_id IS NOT NULL WHERE e.event = 'BR'
),
pairs AS (
    SELECT m.*, m.pct <= b.br_pct AS in_fc_br FROM means m JOIN br b ON b.grp = m.grp
    WHERE m.l_drive IS NOT NULL AND m.l_net IS NOT NULL AND m.n_net IS NOT NULL
)
SELECT coordinate, grp AS pitch_type, count(*) AS points,
       (count(*) * sum(l_drive * n_net) - sum(l_drive) * sum(n_net))
         / sqrt(nullif((count(*) * sum(l_drive * l_drive) - sum(l_drive) * sum(l_drive))
                       * (count(*) * sum(n_net * n_net) - sum(n_net) * sum(n_net)), 0)) AS r_with_muscles,
       (sum(in_fc_br) * sum(in_fc_br * l_drive * n_net) - sum(in_fc_br * l_drive) * sum(in_fc_br * n_net))
         / sqrt(nullif((sum(in_fc_br) * sum(in_fc_br * l_drive * l_drive) - sum(in_fc_br * l_drive) * sum(in_fc_br * l_drive))
                       * (sum(in_fc_br) * sum(in_fc_br * n_net * n_net) - sum(in_fc_br * n_net) * sum(in_fc_br * n_net)), 0)) AS r_with_muscles_fc_br,
       (count(*) * sum(l_net * n_net) - sum(l_net) * sum(n_net))
         / sqrt(nullif((count(*) * sum(l_net * l_net) - sum(l_net) * sum(l_net))
                       * (count(*) * sum(n_net * n_net) - sum(n_net) * sum(n_net)), 0)) AS r_rigid,
       (sum(in_fc_br) * sum(in_fc_br * l_net * n_net) - sum(in_fc_br * l_net) * sum(in_fc_br * n_net))
         / sqrt(nullif((sum(in_fc_br) * sum(in_fc_br * l_net * l_net) - sum(in_fc_br * l_net) * sum(in_fc_br * l_net))
                       * (sum(in_fc_br) * sum(in_fc_br * n_net * n_net) - sum(in_fc_br * n_net) * sum(in_fc_br * n_net)), 0)) AS r_rigid_fc_br
FROM pairs GROUP BY ord, coordinate, grp
ORDER BY ord, grp = 'all', coalesce((SELECT t.ord FROM report_pitch_type t WHERE t.code = grp), 1000), grp;
