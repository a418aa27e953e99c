"""DNV trafficgen encounter situations: import, ship-sized runs and a COLREGs scorecard."""
