this is not xml, just a robot called 'arm' <>
