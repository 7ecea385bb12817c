"""tanker_common: the node runtime shared by tanker_sim, fuzzy_autopilot and reference_generator."""
