"""HTTP routers (thin: they call services) and their request/response schemas."""
