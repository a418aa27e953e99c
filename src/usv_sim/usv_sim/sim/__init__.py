"""The simulation: the dynamics, the obstacle, sensing, the world, lockstep and sim_node."""
