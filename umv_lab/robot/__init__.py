"""The UMV robot: parameters (``params``), collision meshes (``meshes``), USD generator and asset paths."""
