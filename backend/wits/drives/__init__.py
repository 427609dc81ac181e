"""A plan's executed drives: telemetry (wits.telemetry) stored for a plan, listed, read and deleted,
and their API form. Application layer beside plans/: it imports plans and storage, never api/ or jobs/."""
