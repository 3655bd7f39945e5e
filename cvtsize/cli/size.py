"""placeholder"""
def size():
    """Size."""
