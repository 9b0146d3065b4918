"""The pendant's widgets (pure views: they show what they are given and post messages up)."""
