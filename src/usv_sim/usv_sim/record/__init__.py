"""Recording and replay: the MCAP bag, the recorder and live-bridge nodes, rows, the analyzer."""
