"""Results: xarray Datasets with standard names and SI units, NetCDF/CSV I/O, figures."""
