"""Validation: vibrobed against independent codes (LAMMPS) and one reproduction against another."""
