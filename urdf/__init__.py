"""Robot description files shipped with flexjoint (the top-level ``urdf/`` folder)."""
