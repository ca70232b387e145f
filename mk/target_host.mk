# vcoil - read after mk/build.mk (`make -f mk/build.mk -f mk/target_host.mk TB=DIR
# DIR/fwt_haptic`, from mk/target.mk): the one host tool of `make target` that links the
# library, built with the library's own compiler flags and link line.
$(TB)/fwt_haptic: tests/target/haptic_trace.c $(LIB) $(TB)/gen/actuator_params.h
	@mkdir -p $(dir $@)
	@echo "  CC      $@"
	@$(CC) $(CPPFLAGS) -I$(TB)/gen $(filter-out -MMD -MP,$(CFLAGS)) $(LDFLAGS) -o $@ $< $(LIB) $(LDLIBS)
