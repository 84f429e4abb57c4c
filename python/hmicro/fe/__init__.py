"""The kernel inside finite-element hosts: CalculiX (``hmicro.fe.calculix``), OOFEM
(``hmicro.fe.oofem``), Kratos GeoMechanics through its UMAT and UDSM laws
(``hmicro.fe.kratos``), and the layout tables (PROPS, STATEV) that every host's deck needs
(``hmicro.fe.layout``)."""
