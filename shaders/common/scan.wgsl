// Workgroup inclusive scan over 256 invocations (csr, crop).
var<workgroup> sh: array<u32, 256>;

// Inclusive Hillis-Steele scan of sh[0..256]; returns this invocation's inclusive value.
fn wg_scan(lid: u32, v: u32) -> u32 {
    sh[lid] = v;
    workgroupBarrier();
    for (var s = 1u; s < 256u; s = s * 2u) {
        var t = 0u;
        if (lid >= s) {
            t = sh[lid - s];
        }
        workgroupBarrier();
        sh[lid] = sh[lid] + t;
        workgroupBarrier();
    }
    return sh[lid];
}
