"""The live trip monitor: a growing rig log followed, each pull forecast, alarms raised, a web page."""
