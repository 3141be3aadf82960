"""Speed benchmarks: vibrobed's cost per step or per period, against LAMMPS and older vibrobeds."""
