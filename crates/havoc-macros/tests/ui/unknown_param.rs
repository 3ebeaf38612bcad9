// A model! error: unknown param.
havoc_macros::model! {
    model bad {
        param k: stiffness = 1.0e4 N/m;
        input base: x;
        mass m1 = 1 kg;
        link s: base -- m1 { k = kk }
    }
}

fn main() {}
