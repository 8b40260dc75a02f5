-- explore_insert_sim_coord.sql - one free coordinate of a stored simulation.
INSERT INTO simulation_coord (simulation_id, coord, pearson_r, rms, simulated, measured)
VALUES (:simulation_id, :coord, :pearson_r, :rms, :simulated, :measured);
