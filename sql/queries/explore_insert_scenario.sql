-- explore_insert_scenario.sql - a saved what-if scenario (schema/006_explorer.sql).
INSERT INTO whatif_scenario (name, trial_id, model, changes, angle_window, ramp_s, muscle_set, frame_from,
                             frame_to, param_hash, pitchlab_version, created_at)
VALUES (:name, :trial_id, 'lagrange', :changes, :angle_window, :ramp_s, :muscle_set, :frame_from,
        :frame_to, :param_hash, :pitchlab_version, :created_at);
