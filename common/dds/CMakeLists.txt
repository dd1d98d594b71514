# filled in by the dds work
