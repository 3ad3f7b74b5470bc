"""Simulated world: robot model, depth cameras, ray casting, occupancy map and Gymnasium environments."""
