"""Classical perception core (OpenCV, scikit-image, NumPy): segmentation, region properties,
grasp poses, and later 3D geometry. No training code depends on anything here but data."""
