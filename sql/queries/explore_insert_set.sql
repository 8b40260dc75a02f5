-- explore_insert_set.sql - a calibrated muscle_param_set (schema/006_explorer.sql).
INSERT INTO muscle_param_set (name, source, units, description, target, trial_id, frame_from, frame_to,
                              free_coords, start_set, bound_factor, nresid, dof, rms, sigma, initial_cost,
                              cost, iterations, max_iter, xtol, gtol, ftol, rtol, atol, residuals, param_hash, pitchlab_version, created_at)
VALUES (:name, 'calibrated', 'SI', :description, :target, :trial_id, :frame_from, :frame_to,
        :free_coords, :start_set, :bound_factor, :nresid, :dof, :rms, :sigma, :initial_cost,
        :cost, :iterations, :max_iter, :xtol, :gtol, :ftol, :rtol, :atol, :residuals, :param_hash, :pitchlab_version, :created_at);
