"""One screen per mode of the pendant."""
