"""rollwing_ros: digital twin of the Tang-Li-Dowell rolling wing-fuselage wind-tunnel model."""

__version__ = "0.1.0"
