"""Global and local planners; they see the world only through arrays and plain types."""
