-- explore_insert_sim.sql - one `pitchlab simulate` run (schema/006_explorer.sql).
INSERT INTO simulation (trial_id, free_coords, locked_coords, load_mass_kg, initial, muscle_set, switches,
                        stepper, rtol, atol, h0, max_steps, status, frame_from, frame_to, frames, time_s,
                        param_hash, pitchlab_version, created_at)
VALUES (:trial_id, :free_coords, :locked_coords, :load_mass_kg, :initial, :muscle_set, :switches,
        :stepper, :rtol, :atol, :h0, :max_steps, 'ok', :frame_from, :frame_to, :frames, :time_s,
        :param_hash, :pitchlab_version, :created_at);
