"""cuff-fault: CAN fault injection for the cuff bus and the stimulus bus (tools/cuff-fault).

Modules: contract (the DBC files, node ids, E2E), actionlog (JSON-lines log of every
injected action), additive (replay, spoof, flood, dlc, random), gateway (a faulty link
between a node-side and the host-side vcan), sensor (stuck and noisy sensors through the
stimulus bus), cli (the command line).
"""
