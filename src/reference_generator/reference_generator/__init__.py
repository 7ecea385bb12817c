"""reference_generator package."""
