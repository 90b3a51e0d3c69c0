"""The compiled (numba) kernels: mission time and its adjoint gradient per vehicle model, and the
keep-out zones' circle distances. Imported on first use, so keying a problem never loads numba."""
