# hal/: device interfaces, real backends and simulated/replay backends (issue 4).
