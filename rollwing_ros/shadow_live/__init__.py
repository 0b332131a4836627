"""The live shadow: the twin beside a running tunnel test, its departures, re-identification and margins."""
