# host_sim
