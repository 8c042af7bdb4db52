"""The operator GUI and its HTTP/WebSocket API, served from the package (no CDN)."""
