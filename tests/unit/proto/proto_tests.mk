# Unit tests of the generated cuff description.
$(eval $(call c_unit_test,test_cuff_desc,tests/unit/proto/test_cuff_desc.c,))
