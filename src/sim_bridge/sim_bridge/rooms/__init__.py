"""The generator's rules, one module per room type (used by sim_bridge.room_generator)."""
