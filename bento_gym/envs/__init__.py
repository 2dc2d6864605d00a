"""The Bento Arm Gymnasium environments: ``sorting`` (MuJoCo) and ``replay`` (a recorded stream)."""
