"""fuzzy_autopilot package."""
