"""tanker_sim package."""
