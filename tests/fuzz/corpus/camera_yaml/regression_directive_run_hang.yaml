%YAML:1.
---%YAM%YAL:1.0
-----
nameML::1