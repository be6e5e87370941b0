"""The speed-against-error report: ``tanspace sweep`` / ``make report``."""
