//! The device program. On a microcontroller (`target_os = "none"`) it is
//! `no_std` and `no_main` with its own panic handler; on a host it is an
//! ordinary program that prints the estimate, so it can be checked.
#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod device {
    use core::panic::PanicInfo;

    #[panic_handler]
    fn panic(_: &PanicInfo) -> ! {
        loop {}
    }

    /// The reset entry point: computes the estimate and parks.
    #[unsafe(no_mangle)]
    pub extern "C" fn _start() -> ! {
        let params = havoc_embedded_example::arm::Params::default();
        let a = havoc_embedded_example::weighted_wrist_acceleration(
            &params,
            &havoc_embedded_example::GRINDER_SPECTRUM,
        );
        core::hint::black_box(a);
        loop {}
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let params = havoc_embedded_example::arm::Params::default();
    let a = havoc_embedded_example::weighted_wrist_acceleration(
        &params,
        &havoc_embedded_example::GRINDER_SPECTRUM,
    );
    println!("Wh-weighted wrist acceleration: {a:.6} m/s^2");
}
