"""Time-domain runs of the linear and the full vehicle on a road, with their ledgers,
validity fields and CSV columns."""
