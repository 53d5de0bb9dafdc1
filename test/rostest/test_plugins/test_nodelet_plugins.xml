<library path="lib/liblivox_surveillance_test_nodelets">
  <class name="livox_surveillance_test/ZeroCopyProbe" type="livox_surveillance_test::ZeroCopyProbe"
         base_class_type="nodelet::Nodelet">
    <description>Test only: checks that frames arrive in-process as the very object that was published.</description>
  </class>
</library>
