"""Studies that measure: oracle queries versus precision (complexity) and cost versus grid and dimension
(scaling)."""
