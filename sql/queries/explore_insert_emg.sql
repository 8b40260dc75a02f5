-- explore_insert_emg.sql - one muscle of a `pitchlab emg` run (schema/006_explorer.sql).
INSERT INTO emg_result (trial_id, muscle, channel, coord, rms_window, mvc_trial_id, mvc_max, gain, muscle_set,
                        frame_from, frame_to, pearson_r, npair, emg_moment, model_moment, param_hash,
                        pitchlab_version, created_at)
VALUES (:trial_id, :muscle, :channel, :coord, :rms_window, :mvc_trial_id, :mvc_max, :gain, :muscle_set,
        :frame_from, :frame_to, :pearson_r, :npair, :emg_moment, :model_moment, :param_hash,
        :pitchlab_version, :created_at);
