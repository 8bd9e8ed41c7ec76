"""Analysis of a given matrix: controllability, fault tolerance, fatal sets, capacity, tensions."""
