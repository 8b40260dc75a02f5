-- title: Table 3. Lagrangian vs Newtonian model: Pearson r between group-mean moment curves
-- note: r between the group-mean pitch-cycle curves of the Lagrangian model and of the
-- note: Newton-Euler model with the ball (dissertation Tables 18 and 20), over the whole
-- note: cycle (FC-MIR) and over FC-BR only (BR at its mean percentage for the group).
-- note: with_muscles compares the Lagrangian drive moment (net minus the muscle elements, the
-- note: dissertation's "Lagrangian joint moment including muscle elements") with the
-- note: Newtonian net moment; rigid compares the two net moments (Fig. 114: elements removed).
--
-- report_lagrange_newton: coordinate, pitch_type ('all' for every pitch), curve points,
-- r_with_muscles, r_with_muscles_fc_br, r_rigid, r_rigid_fc_br.
DROP VIEW IF EXISTS report_moment_long;
CREATE VIEW report_moment_long AS
WITH c AS (
    SELECT p.pitch_type AS grp, m.* FROM cycle_moment m JOIN pitch_trial p ON p.trial_id = m.trial_id
    UNION ALL
    SELECT 'all' AS grp, m.* FROM cycle_moment m JOIN pitch_trial p ON p.trial_id = m.trial_id
)
SELECT grp, model, point, pct, 1 AS ord, 'GH abduction' AS coordinate, gh_abduction_net_nm AS net, gh_abduction_drive_nm AS drive FROM c
UNION ALL SELECT grp, model, point, pct, 2, 'GH horizontal abduction', gh_horizontal_abduction_net_nm, gh_horizontal_abduction_drive_nm FROM c
UNION ALL SELECT grp, model, point, pct, 3, 'GH rotation', gh_rotation_net_nm, gh_rotation_drive_nm FROM c
UNION ALL SELECT grp, model, point, pct, 4, 'elbow flexion', elbow_flexion_net_nm, elbow_flexion_drive_nm FROM c;

DROP VIEW IF EXISTS report_lagrange_newton;
CREATE VIEW report_lagrange_newton AS
WITH means AS (
    SELECT grp, ord, coordinate, point, avg(pct) AS pct,
           avg(CASE WHEN model = 'lagrange' THEN drive END) AS l_drive,
           avg(CASE WHEN model = 'lagrange' THEN net END) AS l_net,
           avg(CASE WHEN model = 'newton' THEN net END) AS n_net
    FROM report_moment_long GROUP BY grp, ord, coordinate, point
),
br AS (
    SELECT p.pitch_type AS grp, avg(e.pct) AS br_pct FROM trial_event e JOIN pitch_trial p ON p.trial_id = e.trial_id
    WHERE e.event = 'BR' GROUP BY p.pitch_type
    UNION ALL
    SELECT 'all', avg(e.pct) FROM trial_event e JOIN pitch_trial p ON p.trial_id = e.trial_id WHERE e.event = 'BR'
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
ORDER BY ord, grp = 'all', grp;
