<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="Rumoca_00689cb1_eea8_578f_92f7_e630ca7fb3b6">
    <SourceFileSet language="C99">
      <SourceFile name="model.c"/>
      <SourceFile name="rmc_rows.c"/>
      <SourceFile name="rmc_isolators.c"/>
      <SourceFile name="rmc_functions.c"/>
      <SourceFile name="rmc_assign.c"/>
      <SourceFile name="rmc_jacobian.c"/>
      <PreprocessorDefinition name="FMI3_OVERRIDE_FUNCTION_PREFIX" value="1" description="Export the unprefixed FMI 3 shared-library ABI"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
