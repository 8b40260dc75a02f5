-- explore_insert_peak.sql - one baseline-vs-changed row of a saved scenario.
INSERT INTO whatif_peak (scenario_id, quantity, baseline, changed, baseline_frame, changed_frame)
VALUES (:scenario_id, :quantity, :baseline, :changed, :baseline_frame, :changed_frame);
